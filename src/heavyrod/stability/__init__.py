"""Stability of equilibria and the hockling (loop-formation) criterion (docs/stability.md)."""
from __future__ import annotations

from .assess import Resolution, Stability, assess, assess_refined, stability_document
from .hockling import HOCKLING_WARNING, HocklingIndex, hockling_index, hockling_message
from .liftoff import LiftOff, liftoff_test

__all__ = ["Stability", "Resolution", "assess", "assess_refined", "stability_document", "HocklingIndex",
           "hockling_index", "hockling_message", "HOCKLING_WARNING", "LiftOff", "liftoff_test"]
