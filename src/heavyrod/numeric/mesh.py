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


def graded_mesh(epsilon: float, C, *, outer_step: float = 0.05, layer_step: float = 0.5,
                growth: float = 0.25) -> np.ndarray:
    """Mesh on [0, 1] with steps ``h(s) = min(outer_step, layer_step l0 + growth s,
    layer_step l1 + growth (1 - s))``: ``layer_step`` layer widths at each clamp, growing
    geometrically by the factor 1 + ``growth`` into a uniform outer mesh.  Shape (m,)."""
    l0, l1 = layer_widths(epsilon, C)
    h0, h1 = layer_step * l0, layer_step * l1

    def march(h_start):
        pts = [0.0]
        while pts[-1] < 0.5:
            pts.append(pts[-1] + min(outer_step, h_start + growth * pts[-1]))
        return np.array(pts)

    left = march(h0)
    right = 1.0 - march(h1)
    x = np.unique(np.concatenate([left[left < 0.5], [0.5], right[right > 0.5]]))
    # near s = 1/2 the step is outer_step on both sides: drop slivers next to the midpoint
    sliver = (np.abs(x - 0.5) < 0.5 * outer_step) & (x != 0.5)
    return x[~sliver]
