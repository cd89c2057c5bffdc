"""What a person sees and presses on the brick: buttons, screen lines and the status light
(Python 3.5 syntax; runs on the brick).

Vamplew ran the RCX from its buttons: one to start and stop an episode, one to switch
between training and testing. A press counts when the button is let go, so one press
never counts twice.

The EV3's status light has only a red and a green LED per side, so it shows off, red,
green and their mix (orange/amber); Pybricks' YELLOW, (30, 255, 0), cannot be told from
GREEN (issue 12). Five states therefore use colour and blinking: idle orange,
calibrate orange blinking, train green, test green blinking, error red.
"""

POLL_MS = 20  # a loop without a sleep starves ev3dev at nice -10 (docs/ev3-facts.md)

# The EV3 screen is 178 pixels wide (LMS2012 bytecodes, ev3.yml LCD_WIDTH); Pybricks
# v2.0's default font cuts a line at about 26 characters (issue 12, measured).
SCREEN_COLUMNS = 26

# state -> (colour name, blinking); each adapter maps the names to its own colours.
LIGHTS = {"idle": ("orange", False), "calibrate": ("orange", True), "train": ("green", False),
          "test": ("green", True), "error": ("red", False)}
BLINK_MS = 250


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


def wrap(text, width=SCREEN_COLUMNS):
    """``text`` as lines of at most ``width`` characters, broken at spaces where it can
    (a word longer than a line is cut); its own line breaks are kept."""
    lines = []
    for paragraph in text.split("\n"):
        line = ""
        for word in paragraph.split(" "):
            if not word:
                continue
            while len(word) > width:
                if line:
                    lines.append(line)
                    line = ""
                lines.append(word[:width])
                word = word[width:]
            if not line:
                line = word
            elif len(line) + 1 + len(word) <= width:
                line += " " + word
            else:
                lines.append(line)
                line = word
        lines.append(line)
    return lines


class StatusLight:
    """The brick light by program state, steady or blinking.

    Args:
        colours: colour name ("orange", "green", "red") -> the adapter's colour.
        put: sets the light to an adapter colour, or off with None.
        clock: a millisecond clock.
    """

    def __init__(self, colours, put, clock):
        self._colours = colours
        self._put = put
        self._clock = clock
        self._colour = None
        self._blink = False
        self._lit = False
        self._since = 0

    def show(self, state):
        """Light the colour of ``state`` (one of ``LIGHTS``; unknown ones show error)."""
        name, self._blink = LIGHTS.get(state, LIGHTS["error"])
        self._colour = self._colours[name]
        self._lit = True
        self._since = self._clock()
        self._put(self._colour)

    def tick(self):
        """Toggle a blinking light when ``BLINK_MS`` have passed; cheap otherwise."""
        if not self._blink:
            return
        now = self._clock()
        if now - self._since >= BLINK_MS:
            self._lit = not self._lit
            self._since = now
            self._put(self._colour if self._lit else None)
