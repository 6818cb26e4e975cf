"""The README's two fresh-machine commands stay true: the test command is the one .ci/run runs, and the
main-job command names a shipped example that `heavyrod solve` accepts."""
import re
import shlex
from pathlib import Path

from typer.testing import CliRunner

from heavyrod.cli import app

ROOT = Path(__file__).resolve().parents[1]


def _bash_blocks(text: str) -> list[str]:
    return [b.strip() for b in re.findall(r"```bash\n(.*?)```", text, flags=re.S)]


def test_readme_test_command_is_the_ci_command():
    readme = _bash_blocks((ROOT / "README.md").read_text())
    ci = (ROOT / ".ci" / "run").read_text()
    test_commands = [b for b in readme if "pytest" in b]
    assert test_commands, "README has no test command"
    tail = test_commands[0].split("&& ", 2)[-1]  # after venv creation and activation
    assert tail in ci


def test_readme_main_command_runs_a_shipped_example():
    readme = _bash_blocks((ROOT / "README.md").read_text())
    main = next(b for b in readme if "pip install ." in b)
    solve = shlex.split(main.split("&&")[-1])
    assert solve[:2] == ["heavyrod", "solve"]
    case = ROOT / solve[2]
    assert case.is_file()
    result = CliRunner().invoke(app, ["solve", str(case), "--points", "3"])
    assert result.exit_code == 0, result.stderr
