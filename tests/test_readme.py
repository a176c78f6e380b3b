"""The README stays true: its test command is the one CI runs, its commands exist."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _readme_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    blocks = text.split("```bash\n")[1:]
    return [line for b in blocks for line in b.split("```")[0].splitlines() if line.strip()]


def test_ci_runs_the_readme_test_command():
    test_cmd = [c for c in _readme_commands() if "pytest" in c]
    assert test_cmd, "the README must give a test command"
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert test_cmd[0] in ci


def test_readme_comply_subcommands_exist():
    from app.cli import COMMANDS
    used = {c.split()[1] for c in _readme_commands() if c.startswith("comply ")}
    assert used <= set(COMMANDS), used - set(COMMANDS)
