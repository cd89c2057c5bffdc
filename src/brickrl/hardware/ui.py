"""Brick buttons as the on-brick program and the calibration use them (Python 3.5 syntax).

Vamplew ran the RCX from its buttons: one to start and stop an episode, one to switch
between training and testing. A press counts when the button is let go, so one press
never counts twice.
"""

POLL_MS = 20  # a loop without a sleep starves ev3dev at nice -10 (EV3_FACTS.md)


def wait_release(brick, poll_ms=POLL_MS):
    """Wait until no button is pressed."""
    while brick.buttons():
        brick.wait(poll_ms)


def wait_press(brick, allowed=None, poll_ms=POLL_MS):
    """Wait for a press (and its release) of one of ``allowed`` (default any); its name."""
    while True:
        pressed = [b for b in brick.buttons() if allowed is None or b in allowed]
        if pressed:
            wait_release(brick, poll_ms)
            return pressed[0]
        brick.wait(poll_ms)
