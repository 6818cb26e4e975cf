"""Start-up of the CLI: ``heavyrod --help`` lists every command without importing a command module or a
heavy dependency, and the static command table says what the commands themselves say."""
from __future__ import annotations

import importlib.util
import inspect
import json
import subprocess
import sys
from pathlib import Path

import pytest

from heavyrod.cli import COMMANDS

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
HEAVY = ("heavyrod.cli.solve", "heavyrod.cli.lay", "heavyrod.cli.paper", "heavyrod.cli.sweep",
         "heavyrod.numeric", "heavyrod.numeric._kernels", "heavyrod.lay", "heavyrod.sweep",
         "numpy", "scipy", "scipy.optimize", "pint", "numba", "pydantic", "xarray", "dask", "distributed", "matplotlib")


def _loaded_after(code: str) -> dict:
    """The HEAVY modules present in sys.modules after running ``code`` in a fresh interpreter."""
    probe = code + f"\nimport json, sys\nprint(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return {"loaded": json.loads(out.stdout.strip().splitlines()[-1]), "stdout": out.stdout}


def test_import_cli_is_light():
    assert _loaded_after("import heavyrod.cli")["loaded"] == []


def test_help_lists_every_command_and_imports_nothing_heavy():
    run = _loaded_after("import sys\nfrom typer.testing import CliRunner\nfrom heavyrod.cli import app\n"
                        "r = CliRunner().invoke(app, ['--help'])\nassert r.exit_code == 0, r.output\n"
                        "print(r.output)")
    assert run["loaded"] == []
    for name, (module, _) in COMMANDS.items():
        assert (f" {name} " in run["stdout"]) == (importlib.util.find_spec(module) is not None)


@pytest.mark.parametrize("name", [c for c, (m, _) in COMMANDS.items() if importlib.util.find_spec(m)])
def test_command_table_matches_the_command(name):
    """The table names the module that defines the command, and its help is the first paragraph of
    the command's docstring (what ``heavyrod <command> --help`` shows)."""
    import click
    import typer

    from heavyrod.cli import app
    module, short_help = COMMANDS[name]
    group = typer.main.get_command(app)
    command = group.get_command(click.Context(group), name)
    assert command is not None and command.name == name
    (info,) = [i for i in app.registered_commands if i.name == name]
    assert info.callback.__module__ == module
    first = inspect.cleandoc(command.help).split("\n\n")[0]
    assert " ".join(first.split()) == short_help


def test_solve_command_imports_neither_lay_nor_sweep_stack():
    """``heavyrod solve`` imports the solver only: no unit registry, no Dask, no xarray, no plotting,
    no numba (the kernels are numpy), no pydantic (plain command-line values are converted without
    typer's pydantic adapters)."""
    code = ("from typer.testing import CliRunner\nfrom heavyrod.cli import app\n"
            "r = CliRunner().invoke(app, ['solve', '--eps', '0.05', '--end', '0.75', '0.2', '0.1',"
            " '--theta1', '0', '--psi1', '-90', '--points', '50', '--json', '-'])\nassert r.exit_code == 0, r.output")
    loaded = set(_loaded_after(code)["loaded"])
    assert "heavyrod.numeric._kernels" in loaded          # the solve did run the collocation solver
    assert not loaded & {"pint", "xarray", "dask", "distributed", "matplotlib", "heavyrod.lay", "numba", "pydantic",
                         "heavyrod.sweep", "heavyrod.cli.lay", "heavyrod.cli.sweep", "heavyrod.cli.paper"}


# strings as a shell passes them, valid and not, for each plain annotation of the commands' parameters
_PLAIN_SAMPLES = {
    int: ["10", " 10 ", "10.0", "10.", "+10", "-3", "1_000", "1e3", "0x10", "10.5", "", "abc", "\u0663"],
    float: ["1", " 1.5 ", "1e3", "-2.5e-8", "inf", "-inf", "nan", "Infinity", "1_000.5", ".5", "5.", "", "0x1",
            "1,5", "None", "--", "1 m", "\u0661"],
    str: ["tensile", "", " numeric ", "-"],
    bool: ["true", "False", "1", "0", "yes", "off", "maybe"],
}


@pytest.mark.parametrize("annotation", list(_PLAIN_SAMPLES), ids=lambda a: a.__name__)
def test_plain_values_convert_as_typers_pydantic_adapters_would(annotation):
    """The pydantic-free conversion of plain values accepts and rejects what pydantic's lax mode
    (typer's own conversion) does, with the same value."""
    from pydantic import TypeAdapter, ValidationError

    from heavyrod.cli.app import _PLAIN
    for text in _PLAIN_SAMPLES[annotation]:
        try:
            expected = TypeAdapter(annotation).validate_python(text)
        except ValidationError:
            expected = ValueError
        try:
            got = _PLAIN[annotation](text, None, None, None)
        except ValueError:
            got = ValueError
        assert got == expected or (got != got and expected != expected), (annotation, text, got, expected)


def test_commands_convert_every_parameter_without_pydantic():
    """Every parameter of every command (and the --help options) gets the plain conversion, and a
    tuple, a list and a path arrive as typer would pass them."""
    import click
    import typer

    from heavyrod.cli import app
    group = typer.main.get_command(app)
    ctx = click.Context(group)
    for name in [c for c, (m, _) in COMMANDS.items() if importlib.util.find_spec(m)]:
        command = group.get_command(ctx, name)
        for param in command.get_params(click.Context(command)):
            assert type(param._runtime_param).__name__ == "PlainRuntimeParam", (name, param.name)
    solve = group.get_command(ctx, "solve")
    sub = click.Context(solve)
    by_name = {p.name: p for p in solve.get_params(sub)}
    assert by_name["end"].process_value(sub, ("0.75", "0.2", "0.1")) == (0.75, 0.2, 0.1)
    assert by_name["case"].process_value(sub, "case.toml") == Path("case.toml")
    paper = group.get_command(ctx, "paper")
    sub = click.Context(paper)
    errors = {p.name: p for p in paper.get_params(sub)}["error_eps"]
    assert errors.process_value(sub, ("0.01", "1e-3")) == [0.01, 1e-3]
    from heavyrod.cli.app import BadParameter      # typer's (vendored) click exception
    with pytest.raises(BadParameter, match="3 values are required"):
        by_name["end"].process_value(click.Context(solve), ("0.75", "0.2"))


def test_package_names_resolve_lazily_to_their_modules():
    """Every public name of ``heavyrod`` is importable and is the object of the module defining it."""
    import importlib

    import heavyrod
    for name, module in heavyrod._EXPORTS.items():
        assert getattr(heavyrod, name) is getattr(importlib.import_module(f"heavyrod.{module}"), name)
    assert set(heavyrod.__all__) <= set(dir(heavyrod))
    assert heavyrod.__all__ == [*heavyrod._EXPORTS, "__version__"]  # the literal list names every lazy export
    assert heavyrod.__version__
    with pytest.raises(AttributeError):
        heavyrod.no_such_name  # noqa: B018


def test_solve_imports_no_scipy_optimize():
    """The collocation solve from the asymptotic composite needs scipy.linalg only (scipy.optimize is
    imported by the fallbacks that use it)."""
    code = ("from typer.testing import CliRunner\nfrom heavyrod.cli import app\n"
            "r = CliRunner().invoke(app, ['solve', '--eps', '0.05', '--end', '0.75', '0.2', '0.1',"
            " '--theta1', '0', '--psi1', '-90'])\nassert r.exit_code == 0, r.output")
    loaded = set(_loaded_after(code)["loaded"])
    assert "heavyrod.numeric._kernels" in loaded and "scipy.optimize" not in loaded


def test_lay_command_reads_units_without_the_dask_stack(tmp_path):
    """``heavyrod lay`` imports pint without its dask integration (and no xarray, Dask or plotting); a
    library user's pint keeps it (pint.compat.HAS_DASK is what pint found)."""
    code = ("import sys\nfrom heavyrod.cli import main\nsys.argv = ['heavyrod', 'lay', "
            f"{str(EXAMPLES / 'lay/pipe_jlay_12in_1500m.toml')!r}, '--json', {str(tmp_path / 'r.json')!r}]\n"
            "try:\n    main()\nexcept SystemExit as exc:\n    assert exc.code == 0, exc.code")
    loaded = set(_loaded_after(code)["loaded"])
    assert "pint" in loaded and not loaded & {"dask", "distributed", "xarray", "matplotlib", "numba", "pydantic"}
    assert json.loads((tmp_path / "r.json").read_text())["converged"] is True
    library = _loaded_after("import heavyrod.lay.units as u\nu.unit_registry()\nimport pint.compat as c\n"
                            "import importlib.util as i\nassert c.HAS_DASK == (i.find_spec('dask') is not None)")
    assert "pint" in library["loaded"]


def test_in_process_sweep_writes_its_netcdf_without_dask(tmp_path):
    """An in-process ``heavyrod sweep`` builds and writes its Dataset of numpy arrays without importing
    Dask (xarray only probes it), and the file reads back with every point."""
    import xarray as xr

    sweep = tmp_path / "sweep.toml"
    sweep.write_text('[base.problem]\nepsilon = 0.05\nend = [0.75, 0.2, 0.1]\ntheta1_deg = 0.0\npsi1_deg = -90.0\n'
                     '[axes]\n"problem.kappa" = [0.5, 0.75]\n')
    out = tmp_path / "r.nc"
    code = ("import sys\nfrom heavyrod.cli import main\n"
            f"sys.argv = ['heavyrod', 'sweep', {str(sweep)!r}, '--out', {str(out)!r}]\n"
            "try:\n    main()\nexcept SystemExit as exc:\n    assert exc.code == 0, exc.code")
    loaded = set(_loaded_after(code)["loaded"])
    assert "xarray" in loaded and not loaded & {"dask", "distributed"}
    ds = xr.load_dataset(out, engine="h5netcdf")
    assert ds["converged"].values.tolist() == [True, True] and ds.attrs["points"] == 2
