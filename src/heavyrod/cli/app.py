"""The typer application; commands live in sibling modules and register on ``app``.

Exit status contract of every command: 0 success, 2 bad input (one line on stderr naming the
parameter, no traceback), 3 not converged (outputs are still written).
"""
from __future__ import annotations

import functools
import sys

import typer

from ..errors import InputError

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="heavyrod: heavy, bent and twisted elastic rods (pipelines, cables) between two clamps.")

EXIT_OK, EXIT_INPUT, EXIT_NOT_CONVERGED = 0, 2, 3


def input_errors_exit_2(fn):
    """Decorator for command functions: an InputError becomes one line on stderr and exit status 2."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except InputError as exc:
            print(f"heavyrod: error: {exc}", file=sys.stderr)
            raise typer.Exit(EXIT_INPUT) from None

    return wrapper
