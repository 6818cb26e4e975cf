"""The typer application; commands live in sibling modules and register on ``app``.

Exit status contract of every command: 0 success, 2 bad input (one line on stderr naming the
parameter, no traceback), 3 not converged (outputs are still written).
"""
from __future__ import annotations

import functools
import sys

import typer
from typer.core import TyperCommand, TyperGroup

try:  # typer >= 0.2x vendors click as typer._click
    from typer._click.exceptions import UsageError
except ImportError:  # pragma: no cover - older typer on the real click
    from click.exceptions import UsageError

from ..errors import InputError

EXIT_OK, EXIT_INPUT, EXIT_NOT_CONVERGED = 0, 2, 3


def _usage_error_exit(exc: UsageError):
    print(f"heavyrod: error: {' '.join(exc.format_message().split())}", file=sys.stderr)
    raise typer.Exit(EXIT_INPUT) from None


class OneLineUsageGroup(TyperGroup):
    """The top-level group: an unknown command or option (``heavyrod nosuchcmd``) is one line on
    stderr and exit 2 as well; ``heavyrod`` alone still prints the help."""

    def parse_args(self, ctx, args):
        if not args:
            return super().parse_args(ctx, args)
        try:
            return super().parse_args(ctx, args)
        except UsageError as exc:
            _usage_error_exit(exc)

    def resolve_command(self, ctx, args):
        try:
            return super().resolve_command(ctx, args)
        except UsageError as exc:
            _usage_error_exit(exc)


app = typer.Typer(cls=OneLineUsageGroup, add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="heavyrod: heavy, bent and twisted elastic rods (pipelines, cables) between two clamps.")


class OneLineUsageErrors(TyperCommand):
    """Command class (``@app.command(cls=OneLineUsageErrors)``): a flag that click cannot parse (a
    non-number for a float, a missing value, an unknown option) is one line on stderr and exit 2, like
    an InputError, instead of click's multi-line usage panel."""

    def parse_args(self, ctx, args):
        try:
            return super().parse_args(ctx, args)
        except UsageError as exc:
            _usage_error_exit(exc)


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
