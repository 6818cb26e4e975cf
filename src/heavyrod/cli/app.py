"""The typer application; commands live in sibling modules and register on ``app``."""
from __future__ import annotations

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="heavyrod: heavy, bent and twisted elastic rods (pipelines, cables) between two clamps.")
