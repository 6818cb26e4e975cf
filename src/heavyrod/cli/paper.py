"""``heavyrod paper --out DIR``: reproduce Section 4 of the paper (Figures 2-5, the table, the errors)."""
from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from ..errors import InputError
from ..paper import DEFAULT_ERROR_EPSILONS, reproduce
from .app import EXIT_NOT_CONVERGED, EXIT_OK, OneLineUsageErrors, app, input_errors_exit_2
from .solve import one_line_warnings

__all__ = ["paper_command"]


@app.command("paper", cls=OneLineUsageErrors)
@input_errors_exit_2
def paper_command(
    out: Annotated[Path, typer.Option("--out", metavar="DIR", help="Folder for the figures and tables.")],
    asymptotic: Annotated[bool, typer.Option("--asymptotic/--no-asymptotic",
                                             help="Overlay the asymptotic solution and study its error.")] = True,
    error_eps: Annotated[Optional[list[float]], typer.Option(
        "--error-eps", metavar="E", help="epsilon of the error study (repeat the flag; default "
        + ", ".join(f"{e:g}" for e in DEFAULT_ERROR_EPSILONS) + ").")] = None,
    dpi: Annotated[int, typer.Option("--dpi", metavar="N", help="Resolution of the PNG figures.")] = 150,
) -> None:
    """Reproduce Section 4 of the paper: Figures 2-5, the table and the asymptotic error.

    Side and top views of the four cases (numerical solid, two-term outer dashed, one-term inner
    dotted), tension and moment plots, a table of 2 pi Tw, C, end tensions and clamp moments
    (table.md, table.csv), and the asymptotic error versus epsilon (errors.png, errors.csv).
    """
    epsilons = tuple(DEFAULT_ERROR_EPSILONS if error_eps is None else error_eps)
    for e in epsilons:
        if not 0.0 < e <= 0.3:
            raise InputError("--error-eps", e, "a number in (0, 0.3]")
    if not 20 <= dpi <= 1200:
        raise InputError("--dpi", dpi, "an integer in [20, 1200]")
    if out.exists() and not out.is_dir():
        raise InputError("--out", str(out), "a folder (a file of that name exists)")
    with one_line_warnings():
        try:
            result = reproduce(out, asymptotic=asymptotic, error_epsilons=epsilons, dpi=dpi)
        except OSError as exc:
            raise InputError("--out", str(out), f"a writable folder ({exc.strerror or exc})") from None
    typer.echo(result.table, nl=False)
    for note in result.notes:
        typer.echo(f"note: {note}")
    typer.echo(f"wrote {len(result.files)} files to {out}: " + ", ".join(p.name for p in result.files))
    raise typer.Exit(EXIT_OK if result.converged else EXIT_NOT_CONVERGED)
