"""The robot commands: ``export``, ``serve`` and ``calibrate``.

Each is a thin layer over ``brickrl.hardware`` (and ``experiments.export``), and a
user's mistake is one ``Error:`` line with exit code 2 (``group.friendly``).
"""

import json

import click

from brickrl.core.tasks import records

from .group import BadInput, folder, friendly, run_directory

LOW_CONTRAST = 20  # two noise ranges: Vamplew saw noise up to 10% of range on a still surface
ROBOT_TASKS = sorted(name for name, r in records().items() if r.get("ports"))
"""The tasks a robot runs (their records give ports), from the task records."""
CALIBRATED_TASKS = sorted(name for name, r in records().items() if r.get("ports") and r.get("calibration"))


@click.command()
@click.argument("run_dir", callback=run_directory)
@click.option("--target", required=True, type=click.Choice(["ev3dev", "pybricks"]),
              help="ev3dev (python3 and python-ev3dev2) or pybricks (LEGO's EV3 MicroPython).")
@click.option("--out", callback=folder, required=True, help="The folder to write, then copy onto the brick.")
@click.option("--calibration", default=None, help="A calibration.json to take along (else the brick asks).")
@click.option("--accept-loss", is_flag=True, help="Export the run's store even if it lost part of the run.")
@friendly
def export(run_dir, target, out, calibration, accept_loss):
    """Write the brick program for RUN_DIR: main.py, the modules it needs and the learned table."""
    from brickrl.experiments.export import export as export_run

    summary = export_run(run_dir, target, out, calibration, accept_loss, lambda m: click.echo(m, err=True))
    click.echo("Wrote {} ({} modules, {} bytes; table after {} episodes{}).".format(
        summary["out"], summary["modules"], summary["bytes"], summary["episodes_so_far"],
        ", store files: " + ", ".join(summary["store_files"]) if summary["store_files"] else ", no store yet"))
    if target == "ev3dev":
        click.echo("Copy it: scp -r {} robot@ev3dev.local:~/ ; run main.py from the brick's file browser.".format(out))
    else:
        click.echo("Open {} in VS Code with the LEGO MINDSTORMS EV3 MicroPython extension and download it.".format(out))


@click.command()
@click.option("--host", default=None, help="Address to listen on [default: 0.0.0.0; 127.0.0.1 with --sim].")
@click.option("--port", default=8765, show_default=True, type=click.IntRange(0, 65535))
@click.option("--token-file", default=None, help="File holding the shared token (else env BRICKRL_TOKEN).")
@click.option("--sim", "sim_task", default=None,
              help="Serve a simulated robot for TASK ({}).".format(", ".join(ROBOT_TASKS)))
@click.option("--backend", default=None, type=click.Choice(["ev3dev", "pybricks"]),
              help="The robot's library (default: detected).")
@click.option("--task", default="line-follow", show_default=True, type=click.Choice(ROBOT_TASKS),
              help="Which sensors to open on a real robot, at their default ports.")
@click.option("--deadman-ms", default=250, show_default=True, type=click.IntRange(min=1),
              help="Stop the motors when no command arrives for this long.")
@friendly
def serve(host, port, token_file, sim_task, backend, task, deadman_ms):
    """Serve the Brick operations over TCP, for training from a PC (--robot remote:HOST:PORT)."""
    from brickrl.hardware import open_brick
    from brickrl.hardware.server import BrickServer, read_token, run

    token = read_token(token_file)
    if host is None:
        host = "0.0.0.0" if sim_task is None else "127.0.0.1"  # a simulator need not be reachable
    if sim_task is not None:
        from brickrl.hardware.simserve import OperatedSimBrick

        brick = OperatedSimBrick(sim_task)
    else:
        try:
            brick = open_brick(backend, **records()[task]["ports"])
        except (ImportError, RuntimeError) as e:
            raise BadInput(str(e)) from None
        except ValueError as e:  # a sensor missing from its port
            raise BadInput("{} robot: {}".format(task, e)) from None
    server = BrickServer(brick, token, host, port, deadman_ms)
    run(server, "brickrl serving {} on {}:{} (deadman {} ms)".format(
        "a simulated " + sim_task if sim_task else "this robot", server.address[0], server.address[1], deadman_ms))


@click.command()
@click.option("--robot", required=True, help="remote:HOST:PORT of a brickrl serve, or a stock EV3: ev3:usb, ev3:bt:MAC, ev3:wifi:HOST.")
@click.option("--out", required=True, help="Where to write the calibration (JSON).")
@click.option("--task", default="line-follow", show_default=True, type=click.Choice(CALIBRATED_TASKS),
              help="The task whose light sensors (and, on a stock EV3, ports) to calibrate.")
@friendly
def calibrate(robot, out, task):
    """Sample the light sensors over the light and the dark surface; write the scaling."""
    from brickrl.hardware.calibrate import calibrate as run_calibration
    from brickrl.hardware.robot import connect

    ports = records()[task]["ports"]
    try:
        brick = connect(robot, ports=ports)
    except ValueError as e:
        raise BadInput("{} robot: {}".format(task, e)) from None

    def ready(surface):
        brick.prompt(surface)  # the robot shows it; serve --sim's simulated user does it
        try:
            click.prompt("Put the light sensors over the {} surface, then press Enter".format(
                "LIGHT (paper)" if surface == "light" else "DARK (line)"), default="", show_default=False)
        except click.Abort:
            raise BadInput("calibrate waits for Enter twice (sensors over the paper, then over the "
                           "line): run it in a terminal, or pipe two empty lines: "
                           "printf '\\n\\n' | brickrl calibrate ...") from None

    try:
        cal = run_calibration(brick, ready, sensors=sorted(ports["lights"]))
    finally:
        brick.close()
    with open(out, "w") as f:
        json.dump(cal.to_dict(), f, indent=1, sort_keys=True)
    click.echo("light {:.1f}, dark {:.1f}: written to {}".format(cal.light, cal.dark, out))
    if cal.light - cal.dark < LOW_CONTRAST:
        click.echo("Warning: light and dark differ by only {:.1f} (of 100): were the sensors over "
                   "white paper, then over the line?".format(cal.light - cal.dark))
