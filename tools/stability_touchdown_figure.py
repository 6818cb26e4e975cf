"""docs/img/stability_touchdown.png: the hockling cable on a touchdown floor, continued in the clamp rotation.

The power cable of examples/lay/power_cable_hockling.toml with ``[seabed] model = "touchdown"`` (free
lift-off), followed in ``vessel.clamp_rotation`` with a stability verdict (the held span plus the lift-off
test, docs/stability.md) at every point, as ``heavyrod continue`` does.  Left: the twisting moment
against the clamp rotation; right: the double fold, with the lift-off determinant's sign.

    python tools/stability_touchdown_figure.py [PNG]        # about a minute on one core
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "examples" / "lay" / "power_cable_hockling.toml"
TURN = 2.0 * math.pi


def branch():
    """The followed branch and its lay setup (points with verdicts)."""
    from heavyrod.config import load_toml
    from heavyrod.lay.branch import lay_branch_setup
    from heavyrod.numeric.branches import twist_functionals
    from heavyrod.numeric.continuation import ContinuationOptions, follow
    from heavyrod.numeric.touchdown import solve_touchdown
    from heavyrod.stability import assess

    mapping = load_toml(CASE)
    mapping["seabed"]["model"] = "touchdown"
    setup = lay_branch_setup(mapping, "vessel.clamp_rotation", "6500 deg")
    start = solve_touchdown(setup.problem, tol=1e-6)
    options = ContinuationOptions(step=0.3, max_step=3.0, max_points=80)
    return setup, follow(setup.family, start, setup.lam0, setup.target, parameter="phi1", options=options,
                         functionals=twist_functionals(setup.problem, "phi1"), stability=assess)


def plot(setup, br, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from heavyrod.lay.branch import point_scales

    turns = [p.lam / TURN for p in br.points]
    moment = [p.solution.twisting_moment * point_scales(setup, p.solution).moment / 1e3 for p in br.points]
    stable = [p.stability.stable for p in br.points]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, window in zip(axes, (None, (14.998, 15.062))):
        for flag, colour, label in ((True, "tab:blue", "stable"), (False, "tab:red", "unstable (lift-off)")):
            xs = [t for t, s in zip(turns, stable) if s is flag]
            ys = [q for q, s in zip(moment, stable) if s is flag]
            ax.plot(xs, ys, "o", ms=3.5 if window else 2.5, color=colour, label=label)
        ax.plot(turns, moment, "-", color="0.6", lw=0.8, zorder=0)
        folds = br.folds("phi1")
        if window:
            for sp, dy in zip(folds, (-14, 8)):
                ax.plot(sp.lam / TURN, moment[sp.index], "k^", ms=8)
                ax.annotate(f"fold {sp.lam / TURN:.3f} turns", (sp.lam / TURN, moment[sp.index]),
                            textcoords="offset points", xytext=(8, dy), fontsize=8)
        elif folds:
            ax.plot(folds[0].lam / TURN, moment[folds[0].index], "k^", ms=8)
            ax.annotate(f"double fold at {folds[0].lam / TURN:.2f} turns", (folds[0].lam / TURN, moment[folds[0].index]),
                        textcoords="offset points", xytext=(-150, 4), fontsize=8)
        ax.set_xlabel("clamp rotation [turns]")
        ax.set_ylabel("twisting moment Q [kN m]")
        if window:
            ax.set_xlim(*window)
            lo = min(q for t, q in zip(turns, moment) if window[0] <= t <= window[1])
            hi = max(q for t, q in zip(turns, moment) if window[0] <= t <= window[1])
            ax.set_ylim(lo - 0.02 * (hi - lo) - 0.01, hi + 0.02 * (hi - lo) + 0.01)
            ax.set_title("the double fold: the lift-off turns unstable and back", fontsize=10)
        else:
            ax.set_title("power cable, touchdown floor: branch in the clamp rotation", fontsize=10)
        ax.legend(fontsize=8, loc="lower right" if window else "upper left")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main() -> None:
    setup, br = branch()
    for i, p in enumerate(br.points):
        st = p.stability
        print(f"{i:3d} {p.lam / TURN:9.5f} turns  index {st.index} (span {st.fine.index}, lift-off "
              f"{'stable' if st.liftoff.stable else 'UNSTABLE'}, det {st.liftoff.determinant:+.3g})  "
              f"min eig {st.min_eigenvalue:.4g}  resolved {st.resolved}  {p.special or ''}")
    plot(setup, br, sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "docs" / "img" / "stability_touchdown.png"))


if __name__ == "__main__":
    main()
