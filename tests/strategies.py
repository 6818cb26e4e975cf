"""Hypothesis strategies for heavyrod's reliability tests (issue 7).

Feasible problems are drawn through :func:`heavyrod.campaign.problem_from_unit`, the same map from the
unit cube that the large campaign (``python -m heavyrod.campaign``) samples with numpy, so that the
default test suite and the campaign explore one documented distribution and hypothesis can shrink a
failing case coordinate by coordinate.

Bad values come per parameter: each strategy below yields only values that the named parameter must
reject, so a test can demand an :class:`heavyrod.InputError` naming exactly that parameter.
"""
from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

from heavyrod.campaign import N_COORDINATES, problem_from_unit

__all__ = ["unit_points", "feasible_problems", "junk", "bad_scalar", "bad_positive", "bad_sigma",
           "bad_vector", "bad_end", "bad_unit_vector", "any_value"]

unit_points = st.tuples(*[st.floats(0.0, 1.0, allow_nan=False)] * N_COORDINATES)
"""Points of the unit cube [0, 1]^N_COORDINATES, the coordinates of a campaign case."""

feasible_problems = unit_points.map(problem_from_unit)
"""RodProblems with a reachable end (|A1| <= 0.95), any clamp tangent away from the Euler-angle
singularity, log-uniform epsilon in [1e-4, 0.2], kappa in [0.5, 1], both twist conditions and both
branches (see :func:`heavyrod.campaign.problem_from_unit`)."""

_non_finite = st.sampled_from([math.nan, math.inf, -math.inf, np.float64("nan"), np.float32("inf")])
_huge_int = st.integers(min_value=2**1024, max_value=2**1100) | st.integers(max_value=-(2**1024),
                                                                             min_value=-(2**1100))
_not_a_number = st.one_of(
    st.none(), st.booleans(), st.just(np.True_), st.text(max_size=20), st.binary(max_size=20),
    st.complex_numbers(allow_nan=False, allow_infinity=False).filter(lambda z: z.imag != 0),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2), st.just(object()),
    st.sampled_from(["0.1", "1e-3", "nan", b"1", "1 m"]),
    st.lists(st.floats(allow_nan=False), min_size=1, max_size=4).map(np.asarray),
)
junk = st.one_of(_non_finite, _huge_int, _not_a_number)
"""Values that are not a finite real number of any kind (non-finite, overflowing, wrong types)."""

bad_scalar = junk
"""Invalid for every real scalar parameter (phi1, total_twist, depth, theta1, psi1)."""

bad_positive = st.one_of(junk, st.floats(max_value=0.0, allow_nan=False, allow_infinity=False),
                         st.integers(max_value=0))
"""Invalid for a parameter that must be a finite number > 0 (kappa)."""

bad_epsilon = st.one_of(bad_positive, st.floats(1e150, 1e308), st.floats(1e-320, 1e-150))
"""Invalid epsilon: also outside (1e-150, 1e150), where epsilon^2 would over- or underflow."""

bad_sigma = st.one_of(junk, st.floats(max_value=-1e-12, allow_infinity=False),
                      st.floats(min_value=1.0, allow_infinity=False))
"""Invalid sigma = m_f/m: outside [0, 1) or not a number."""

_finite_floats = st.floats(-1e6, 1e6, allow_nan=False)
bad_vector = st.one_of(
    junk.filter(lambda v: not isinstance(v, np.ndarray) or v.shape != (3,)),
    st.lists(_finite_floats, max_size=6).filter(lambda v: len(v) != 3),
    st.tuples(_non_finite, _finite_floats, _finite_floats).flatmap(st.permutations),
    st.tuples(_huge_int, _finite_floats, _finite_floats).flatmap(st.permutations),
    st.tuples(st.text(max_size=3), _finite_floats, _finite_floats).flatmap(st.permutations),
    st.just([[0.1, 0.1, 0.1]]), st.just([0.1, [0.1, 0.1]]), st.just(np.zeros((3, 1))),
    st.just([True, False, False]),
)
"""Invalid for every 3-vector parameter: wrong length or shape, non-finite or non-numeric entries."""

bad_end = st.one_of(bad_vector, st.tuples(_finite_floats, _finite_floats, _finite_floats)
                    .filter(lambda v: math.hypot(*v) >= 1.0))
"""Invalid top clamp A1 (with A0 = 0): not a vector, or out of reach, |A1| >= 1."""

bad_unit_vector = st.one_of(bad_vector, st.tuples(_finite_floats, _finite_floats, _finite_floats)
                            .filter(lambda v: abs(math.hypot(*v) - 1.0) > 1e-6),
                            st.sampled_from([(0.0, 1.0, 0.0), (0.0, -1.0, 0.0)]))
"""Invalid clamp tangent under the rotation condition: not a unit vector, or at theta = +-90 deg."""

any_value = st.one_of(junk, st.floats(), st.integers(), bad_vector,
                      st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(-2, 2)))
"""Anything at all, valid or not: for 'InputError or a valid object, never another exception'."""
