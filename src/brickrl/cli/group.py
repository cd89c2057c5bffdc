"""The ``brickrl`` group and its error handling.

A user's mistake (a bad name, value or file) prints one line, ``Error: ...``, and
exits with code 2; nothing that looks like a complete result is left behind.
"""

import functools
import json
import os
import sqlite3
import sys

import click

from brickrl import __version__


class BadInput(click.ClickException):
    exit_code = 2


class OneLineGroup(click.Group):
    """Every error is one line on stderr, ``Error: ...``, including click's own usage
    errors (which would otherwise add the usage and a hint)."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        try:
            code = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except click.ClickException as e:
            click.echo("Error: {}".format(e.format_message()), err=True)
            sys.exit(e.exit_code)
        except click.Abort:  # Ctrl-C in a command that keeps nothing half-written
            click.echo("Interrupted (Ctrl-C); stopped.", err=True)
            sys.exit(130)
        if isinstance(code, int) and code:
            sys.exit(code)


def friendly(fn):
    """Turn what a user can cause (a bad value, a missing or unwritable file, a busy port,
    an unreachable robot, a failed run) into one line and exit code 2."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except FileExistsError as e:  # a folder made (exist_ok) where a file is
            raise BadInput("{} is a file, not a folder".format(e.filename)) from None
        except NotADirectoryError as e:
            raise BadInput("{}: a folder on that path is a file".format(e.filename)) from None
        except (ValueError, OSError, sqlite3.Error, RuntimeError) as e:
            raise BadInput(str(e) or type(e).__name__) from None

    return wrapper


def folder(ctx, param, value):
    """A click callback for an option naming a folder to write: refuse an existing file there."""
    if value is not None and os.path.exists(value) and not os.path.isdir(value):
        raise BadInput("{} {} is a file, not a folder: give a folder's path".format(param.opts[0], value))
    return value


def echo_json(data):
    click.echo(json.dumps(data, indent=2, sort_keys=True))


@click.group(cls=OneLineGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="brickrl")
def main():
    """Reinforcement learning on LEGO Mindstorms robots: simulator, PC and EV3 brick."""




def run_directory(ctx, param, value):
    """A click callback for a RUN_DIR argument: refuse a file (a results database, say) there."""
    if value is not None and os.path.isfile(value):
        raise BadInput("{} is a file; {} takes a run directory (the folder brickrl train writes)".format(
            value, ctx.info_name))
    return value
