"""The walking task's core: observation, reward, actions and the pause gait, over a
scripted brick (the simulator's legs are tested in tests/sim/test_walker.py)."""

from brickrl.core import Random
from brickrl.core.tasks.walker import (
    BOTH,
    LEFT_ONLY,
    RIGHT_ONLY,
    BrightnessChange,
    PauseGait,
    WalkerTask,
    action_of,
)
from support import close, raises


class ScriptedBrick:
    """Cranks that turn 30 crank degrees per step when powered (gear ratio 5), contact
    sensors pressed within 20 degrees of rest, and a scripted light reading."""

    def __init__(self, lights=None):
        self.cranks = [0.0, 0.0]
        self.powers = (0, 0)
        self.lights = list(lights or [50])
        self.reads = 0

    def drive(self, left, right):
        self.powers = (left, right)

    def stop(self):
        self.powers = (0, 0)

    def wait(self, ms):
        for i in (0, 1):
            if self.powers[i]:
                self.cranks[i] += 30.0

    def touch(self, sensor):
        angle = self.cranks[0 if sensor == "left" else 1] % 360.0
        return angle <= 20.0 or angle >= 340.0

    def angle(self, motor):
        return int(round(self.cranks[0 if motor == "left" else 1] * 5))

    def light(self, sensor):
        if sensor != "front":
            raise ValueError("no light sensor {!r}".format(sensor))
        value = self.lights[min(self.reads, len(self.lights) - 1)]
        self.reads += 1
        return value


def _task(brick, **options):
    return WalkerTask(brick, lambda: False, **options)


def test_counts_start_at_zero_and_count_active_steps_in_minus_half_to_half():
    task = _task(ScriptedBrick(), max_count=4)
    assert close(task.reset(Random(0)), [-0.5, -0.5, 0.0])
    obs, _, _ = task.step(LEFT_ONLY)
    assert task.counts == [1, 0] and close(obs, [-0.25, -0.5, 0.125])
    for _ in range(4):
        obs, _, _ = task.step(LEFT_ONLY)
    assert close(obs, [0.5, -0.5, 0.5])  # 5 steps clip at max_count
    obs, _, _ = task.step(RIGHT_ONLY)
    assert task.counts == [5, 1]


def test_a_pressed_contact_sensor_resets_its_count():
    task = _task(ScriptedBrick())
    task.reset(Random(0))
    for _ in range(11):
        task.step(BOTH)
    assert task.counts == [11, 11]
    task.step(BOTH)  # 12 x 30 degrees: back at rest, both sensors pressed
    assert task.counts == [0, 0]


def test_encoder_features_are_the_crank_angles_and_their_difference():
    brick = ScriptedBrick()
    task = _task(brick, encoders=True)
    obs = task.reset(Random(0))
    assert task.n_features == 9 and len(obs) == 9
    assert close(obs[3:], [0.0, 0.5, 0.0, 0.5, 0.0, 0.5])
    for _ in range(3):
        obs, _, _ = task.step(LEFT_ONLY)  # left crank at 90 degrees, right at rest
    assert close(obs[3:], [0.5, 0.0, 0.0, 0.5, 0.5, 0.0], 1e-6)
    assert max(abs(x) for x in obs) <= 0.5


def test_encoder_angles_count_from_where_the_episode_started():
    brick = ScriptedBrick()
    brick.cranks = [360.0 * 3, 720.0]
    task = _task(brick, encoders=True)
    assert close(task.reset(Random(0))[3:], [0.0, 0.5, 0.0, 0.5, 0.0, 0.5])


def test_reward_is_the_sign_of_the_brightness_change_beyond_the_dead_band():
    reward = BrightnessChange(dead_band=2)
    assert reward(40, 43) == 1.0 and reward(40, 37) == -1.0
    assert reward(40, 42) == 0.0 and reward(40, 38) == 0.0
    task = _task(ScriptedBrick([40, 41, 41, 39]))
    task.reset(Random(0))
    assert [task.step(BOTH)[1] for _ in range(3)] == [1.0, 0.0, -1.0]


def test_actions_drive_the_motors_as_in_the_paper():
    brick = ScriptedBrick()
    task = _task(brick)
    task.reset(Random(0))
    for action, powers in ((BOTH, (100, 100)), (LEFT_ONLY, (100, 0)), (RIGHT_ONLY, (0, 100))):
        task.step(action)
        assert brick.powers == powers
    assert action_of(True, False) == LEFT_ONLY and action_of(False, True) == RIGHT_ONLY
    assert "both motors off" in raises(ValueError, action_of, False, False)


def test_bad_arguments_are_refused():
    brick = ScriptedBrick()
    assert "dead_band" in raises(ValueError, BrightnessChange, -1)
    assert "dead_band" in raises(ValueError, BrightnessChange, float("nan"))
    assert "max_count" in raises(ValueError, _task, brick, max_count=0)
    assert "gear_ratio" in raises(ValueError, _task, brick, gear_ratio=0)
    assert "reward" in raises(ValueError, _task, brick, reward="forward")
    task = _task(brick)
    task.reset(Random(0))
    assert "action" in raises(ValueError, task.step, 3)
    assert "reward" in raises(ValueError, _task(brick, reward=lambda a, b: float("nan")).step, BOTH)
    assert "pause" in raises(ValueError, PauseGait, -1)
    assert "pause" in raises(ValueError, PauseGait, 1.5)


def test_pause_gait_pauses_one_side_at_a_time_from_the_symmetric_start():
    brick = ScriptedBrick()
    gait = PauseGait(3)
    actions = []
    gaps = set()
    for _ in range(30):
        action = gait.act(brick)
        actions.append(action)
        brick.drive(100 if action != RIGHT_ONLY else 0, 100 if action != LEFT_ONLY else 0)
        brick.wait(150)
        if action == BOTH:
            gaps.add((brick.cranks[0] - brick.cranks[1]) % 360.0)
    # The left pauses first for 3 steps while the right runs; then each side pauses
    # 3 steps whenever it comes back to rest, never both at once.
    assert actions[:4] == [RIGHT_ONLY] * 3 + [BOTH]
    assert actions.count(LEFT_ONLY) >= 3 and actions.count(RIGHT_ONLY) >= 6
    assert gaps == {270.0}  # running together, the left 3 steps (90 degrees) behind


def test_pause_zero_runs_both_motors_always():
    brick = ScriptedBrick()
    gait = PauseGait(0)
    actions = []
    for _ in range(24):
        actions.append(gait.act(brick))
        brick.drive(100, 100)
        brick.wait(150)
    assert actions == [BOTH] * 24
