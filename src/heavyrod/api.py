"""One entry point: :func:`solve` a :class:`~heavyrod.problem.RodProblem` by either method."""
from __future__ import annotations

import inspect

from .errors import InputError
from .problem import RodProblem
from .solution import RodSolution

__all__ = ["solve", "METHODS"]

METHODS = ("numeric", "asymptotic")


def solve(problem: RodProblem, method: str = "numeric", **options) -> RodSolution:
    """Solve ``problem``.

    ``method="numeric"``: the full nonlinear BVP of Eq. (13) by collocation
    (:func:`heavyrod.numeric.solve`); ``method="asymptotic"``: the matched asymptotic composite of
    Section 3 (:func:`heavyrod.asymptotic.solve`).  ``options`` go to that function.
    """
    if not isinstance(problem, RodProblem):
        raise InputError("problem", problem, "a heavyrod.RodProblem")
    if not isinstance(method, str):
        raise InputError("method", method, f"one of {', '.join(METHODS)}")
    if method == "numeric":
        from .numeric import solve as _solve
    elif method == "asymptotic":
        from .asymptotic import solve as _solve
    else:
        raise InputError("method", method, f"one of {', '.join(METHODS)}")
    params = inspect.signature(_solve).parameters
    if not any(p.kind is p.VAR_KEYWORD for p in params.values()):
        known = [n for n, p in params.items() if p.kind is p.KEYWORD_ONLY]
        for name, value in options.items():
            if name not in known:
                raise InputError(name, value, f"an option of the {method} method ({', '.join(known) or 'none'})")
    return _solve(problem, **options)
