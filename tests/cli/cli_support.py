"""What the CLI tests share: run a command, and check a user mistake's one-line error."""

from click.testing import CliRunner

from brickrl.cli import main


def run_cli(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def one_line_error(result, text):
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: ") and text in lines[0], result.output
