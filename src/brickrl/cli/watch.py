"""Watching learning as it happens: ``brickrl watch``, and ``--watch`` / ``--tensorboard`` for
``train`` and ``sweep`` (the options and what they do around a run, declared here once)."""

import contextlib
import os
import sys
import time

import click

from .group import friendly

LOCALHOST = "127.0.0.1"
LINGER_S = 5.0
"""Without a terminal to press Ctrl-C in, the page stays up this long after the run ends
(open pages show how it ended), then stops."""


def say(message):
    click.echo(message, err=True)


@click.command()
@click.argument("source")
@click.option("--host", default=LOCALHOST, show_default=True,
              help="Address to serve on; any other than 127.0.0.1 (e.g. 0.0.0.0 for a projector's machine) "
                   "puts a random token in the page's address.")
@click.option("--port", default=0, type=click.IntRange(0, 65535), help="Port (default: a free one).")
@friendly
def watch(source, host, port):
    """A live page of a run directory or a sweep's results database, updated as it is written."""
    from brickrl.experiments.report.watch import follower
    from brickrl.experiments.report.watch_server import address, bind, new_token, serve, yield_cpu

    if not os.path.exists(source):
        raise ValueError("nothing to watch at {}: give a run directory or a results database".format(source))
    runs = _runs_inside(source)
    if runs:
        inside = ", ".join(runs[:4]) + (", ..." if len(runs) > 4 else "")
        raise ValueError("{} holds no run of its own, but run directories inside it ({}): watch one of "
                         "them".format(source, inside))
    watched = follower(source)
    sock = bind(host, port)
    token = new_token(host)
    click.echo("Watching {} at {} (Ctrl-C to stop)".format(source, address(sock, host, token)))
    yield_cpu()
    try:
        serve(sock, watched, token)
    except KeyboardInterrupt:
        pass


def _runs_inside(folder):
    """The run directories just inside ``folder`` when it holds no run itself (a parent given
    by mistake, which the page would wait on for ever); [] otherwise."""
    if not os.path.isdir(folder) or os.path.exists(os.path.join(folder, "config.json")):
        return []
    return sorted(name for name in os.listdir(folder)
                  if os.path.isfile(os.path.join(folder, name, "config.json")))


def watch_options(command):
    """``--watch`` and ``--watch-host`` for a command that trains."""
    command = click.option("--watch-host", default=LOCALHOST, show_default=True,
                           help="With --watch: the address to serve the page on (others get a token in the "
                                "address).")(command)
    return click.option("--watch", "watch_page", is_flag=True,
                        help="Serve a live page of the learning (its address is printed).")(command)


def tensorboard_option(command):
    return click.option("--tensorboard", "tensorboard_dir", default=None, metavar="DIR",
                        help="Also write per-episode scalars for TensorBoard here, one run per brickrl run "
                             "(needs brickrl[tensorboard]).")(command)


@contextlib.contextmanager
def live_page(source, kind, on, host):
    """While the block trains: the page of ``source`` (a "run" directory or a "sweep"'s
    database) served by a child process. When the block ends, the page stays up until
    Ctrl-C (on a terminal) or LINGER_S."""
    if not on:
        if host != LOCALHOST:
            raise ValueError("--watch-host is for --watch (the live page); give both")
        yield
        return
    from brickrl.experiments.report.watch_server import start, stop


    child, url = start(source, kind, host)
    say("Watch the learning at {}".format(url))
    started = time.time()
    try:
        yield
    except BaseException:
        _linger(source, url, started)
        raise
    else:
        _linger(source, url, started)
    finally:
        stop(child)


def _written_since(source, started):
    for path in (source, os.path.join(source, "status.json"), source + "-wal"):
        with contextlib.suppress(OSError):
            if os.path.getmtime(path) >= started - 1:
                return True
    return False


def _linger(source, url, started):
    if not _written_since(source, started):  # refused before it started: nothing new to show
        return
    interactive = sys.stdin.isatty()
    if interactive:
        say("The page stays up at {}: Ctrl-C to stop it".format(url))
    try:
        time.sleep(3600 * 24 * 365 if interactive else LINGER_S)
    except KeyboardInterrupt:  # what ends the wait: the run's own result stands
        pass


@contextlib.contextmanager
def tensorboard_run(log_dir, config, run_dir):
    """The ``on_rows`` of the trainer that writes a run's TensorBoard log, or None."""
    if log_dir is None:
        yield None
        return
    from brickrl.experiments.report.tensorboard import RunLog

    log = RunLog(log_dir, config, os.path.abspath(run_dir))
    say("TensorBoard log: {}".format(os.path.abspath(log.path)))
    try:
        yield log.add
    finally:
        log.close()


@contextlib.contextmanager
def tensorboard_sweep(log_dir):
    """The ``on_run`` of a sweep that writes each run's TensorBoard log, or None."""
    if log_dir is None:
        yield None
        return
    from brickrl.experiments.report.tensorboard import RunLog, check_available

    check_available()

    def on_run(config, job_hash, rows):
        log = RunLog(log_dir, config, job_hash)
        log.add(rows)
        log.close()

    say("TensorBoard logs: {}".format(os.path.abspath(log_dir)))
    yield on_run
