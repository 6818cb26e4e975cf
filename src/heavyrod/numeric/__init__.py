"""The full nonlinear boundary-value problem of Eq. (13), solved by Gauss-Legendre collocation.

Public API: :func:`solve` (a :class:`~heavyrod.problem.RodProblem` -> :class:`NumericSolution`) and
the generic engine :func:`~heavyrod.numeric.collocation.solve_collocation` (scipy.solve_bvp-like).
"""
from __future__ import annotations

from .collocation import CollocationResult, solve_collocation
from .formulation import RodSystem
from .solution import NumericSolution
from .solver import solve

__all__ = ["solve", "NumericSolution", "RodSystem", "solve_collocation", "CollocationResult"]
