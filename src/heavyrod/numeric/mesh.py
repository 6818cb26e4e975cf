"""Initial meshes graded into the two clamp layers (widths eps/sqrt|T(0)| and eps/sqrt|T(1)|)."""
from __future__ import annotations

import numpy as np

__all__ = ["layer_widths", "graded_mesh"]

_MIN_TENSION = 0.05   # floor on the tension used for the layer width (slack or compressive ends)


def layer_widths(epsilon: float, C) -> tuple[float, float]:
    """Clamp-layer widths (l0, l1) = (eps/sqrt|C|, eps/sqrt|j - C|): the outer tension vector is
    s j - C (Eq. 10 with V = 0), of size |C| at s = 0 and |j - C| at s = 1 (Section 3.2)."""
    C = np.asarray(C, float)
    T0 = max(float(np.linalg.norm(C)), _MIN_TENSION)
    T1 = max(float(np.linalg.norm(np.array([0.0, 1.0, 0.0]) - C)), _MIN_TENSION)
    return epsilon / np.sqrt(T0), epsilon / np.sqrt(T1)


def graded_mesh(epsilon: float, C, *, tol: float = 1e-8, order: int = 7, outer_step: float = 0.1,
                layer_step: float = 0.25, inner_growth: float = 0.12, outer_growth: float = 0.4) -> np.ndarray:
    """Mesh on [0, 1] graded into both clamp layers.  Shape (m,).

    From each clamp the step starts at ``layer_step`` layer widths, grows by the factor
    1 + ``inner_growth`` per interval up to one layer width (where the layer solution has structure),
    then by 1 + ``outer_growth`` up to ``outer_step``.  The defaults suit 6-stage collocation
    (``order`` = 7 between mesh points) at ``tol`` = 1e-8 on the position (the meshes the error
    control converges to); steps scale as (tol/1e-8)^(1/order), up to ``outer_step``.
    """
    scale = min((tol / 1e-8) ** (1.0 / order), 4.0)
    l0, l1 = layer_widths(epsilon, C)
    outer = min(outer_step * scale, outer_step)

    def march(width):
        h = min(layer_step * scale * width, outer)
        pts = [0.0]
        while pts[-1] < 0.5:
            pts.append(pts[-1] + h)
            h = min(h * (1.0 + (inner_growth if h < width else outer_growth)), outer)
        return np.array(pts)

    left = march(l0)
    right = 1.0 - march(l1)
    x = np.unique(np.concatenate([left[left < 0.5], [0.5], right[right > 0.5]]))
    # near s = 1/2 the step is (close to) the outer step on both sides: drop slivers next to it
    sliver = (np.abs(x - 0.5) < 0.5 * min(np.diff(left)[-1], -np.diff(right)[-1])) & (x != 0.5)
    return x[~sliver]
