"""What the CLI tests share: run a command, and check a user mistake's one-line error."""

import subprocess
import sys

from click.testing import CliRunner

from brickrl.cli import main


def run_cli(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def run_process(*args, cwd=None):
    """``python -m brickrl ARGS`` as a process of its own: its ``subprocess.CompletedProcess``."""
    return subprocess.run([sys.executable, "-m", "brickrl"] + [str(a) for a in args], cwd=cwd,
                          capture_output=True, text=True, timeout=600)


def one_line_process_error(done, text):
    """``run_process``'s process ended on a user mistake's one line naming ``text``."""
    output = done.stdout + done.stderr
    lines = output.strip().splitlines()
    assert done.returncode == 2, output
    assert len(lines) == 1 and lines[0].startswith("Error: ") and text in lines[0], output


def one_line_error(result, text):
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: ") and text in lines[0], result.output
