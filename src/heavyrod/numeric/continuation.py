"""Continuation in epsilon: from a stiff rod (epsilon ~ 0.3) down to the requested epsilon.

Geometric steps ``eps_next = factor * eps``; the factor adapts to the Newton iteration count (few
iterations -> bolder steps, a failed step -> timid ones), with a minimum step (``max_factor``) below
which the continuation stops with :attr:`~heavyrod.solution.Status.CONTINUATION_FAILED` -- it never
halves forever.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..solution import Status

__all__ = ["ContinuationOutcome", "continue_in_epsilon"]


@dataclass(frozen=True)
class ContinuationOutcome:
    """Result of :func:`continue_in_epsilon`: the last successful step (``solution``, at ``epsilon``),
    the status (SUCCESS when ``epsilon`` reached the target), the path and the Newton iterations."""

    status: Status
    solution: object
    epsilon: float
    path: tuple[float, ...]
    iterations: int


def continue_in_epsilon(step: Callable, start, eps_start: float, eps_target: float, *,
                        factor: float = 0.3, min_factor: float = 0.02, max_factor: float = 0.9,
                        easy_iterations: int = 6, max_steps: int = 200) -> ContinuationOutcome:
    """Walk epsilon from ``eps_start`` (where ``start`` solves) down to ``eps_target``.

    ``step(eps, previous) -> (success: bool, solution, iterations: int)`` solves at ``eps`` from the
    solution at the previous epsilon.  Returns the outcome; the target itself is hit exactly.
    """
    current, eps, path, total = start, eps_start, [eps_start], 0
    for _ in range(max_steps):
        if eps <= eps_target:
            return ContinuationOutcome(Status.SUCCESS, current, eps, tuple(path), total)
        eps_next = max(eps_target, eps * factor)
        ok, solution, iterations = step(eps_next, current)
        total += iterations
        if ok:
            current, eps = solution, eps_next
            path.append(eps)
            if iterations <= easy_iterations:
                factor = max(min_factor, factor**1.5)
        else:
            factor = factor**0.5
            if factor > max_factor:
                break
    return ContinuationOutcome(Status.CONTINUATION_FAILED, current, eps, tuple(path), total)
