"""Gymnasium environments over the simulated tasks, for interoperability.

``brickrl/LineFollow-v0``, ``brickrl/BeaconSeek-v0`` and ``brickrl/Walker-v0`` are registered when
``brickrl.sim`` is imported (or use ``gymnasium.make("brickrl.sim:brickrl/LineFollow-v0")``).
Time limits come from the registration's ``max_episode_steps`` (a ``TimeLimit``
wrapper), not from the dynamics. brickrl's own trainer drives the core tasks
directly, without these wrappers, for speed.

Each env owns its generator (``self.np_random``); ``reset(seed=...)`` reseeds the
world's noise and the start pose from it, so a seeded rollout repeats exactly.
"""


import gymnasium as gym
import numpy as np
from gymnasium import spaces

from brickrl.core.rng import Random

from .beacon import BeaconSim
from .line_follow import LineFollowSim
from .walker import WalkerSim


class _SimEnv(gym.Env):
    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, render_mode=None):
        if render_mode not in (None, "rgb_array"):
            raise ValueError("render_mode must be None or 'rgb_array', got {!r}".format(render_mode))
        self.render_mode = render_mode
        self._rng = Random(0)

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        self._reseed()
        return self._obs(self.sim.reset(self._rng)), self.sim.info()

    def step(self, action):
        obs, reward, terminated = self.sim.step(int(action))
        return self._obs(obs), float(reward), bool(terminated), False, self.sim.info()

    def _obs(self, obs):
        """A Box observation as float32; a Discrete one as an int."""
        if isinstance(self.observation_space, spaces.Discrete):
            return int(obs)
        return np.asarray(obs, dtype=np.float32)

    def _reseed(self):
        self.sim.reseed(int(self.np_random.integers(2 ** 63)))
        self._rng = Random(int(self.np_random.integers(2 ** 32)))

    def render(self):
        """An RGB picture of the mat (4 mm per pixel) with the robot as a red disc."""
        if self.render_mode != "rgb_array":
            return None
        mat = self.sim.mat
        step = max(1, int(round(4.0 / mat.mm_per_px)))
        grey = mat.reflectance[::step, ::step].astype(np.float32) * 2.5
        image = np.repeat(np.clip(grey, 0, 255).astype(np.uint8)[::-1, :, None], 3, axis=2)
        w = self.sim.world
        rows, cols = image.shape[:2]
        cy = rows - 1 - int(w.y / mat.mm_per_px / step)
        cx = int(w.x / mat.mm_per_px / step)
        r = int(w.robot.body_radius_mm / mat.mm_per_px / step / 2)
        yy, xx = np.ogrid[:rows, :cols]
        image[(yy - cy) ** 2 + (xx - cx) ** 2 <= r * r] = (220, 30, 30)
        return image


class LineFollowEnv(_SimEnv):
    """Vamplew's line follower: obs = two calibrated light readings in [-0.5, 0.5];
    3 actions (forward, left, right); ``info`` carries the truth (progress, bends,
    on-track). Options are those of ``sim.line_follow.LineFollowSim``."""

    def __init__(self, render_mode=None, **options):
        super().__init__(render_mode)
        self.sim = LineFollowSim(**options)
        self.observation_space = spaces.Box(-0.5, 0.5, shape=(2,), dtype=np.float32)
        self.action_space = spaces.Discrete(self.sim.n_actions)


class BeaconSeekEnv(_SimEnv):
    """The SOQ paper's beacon search: obs = one of ``n_states`` discrete IR states;
    8 actions for the tracked robot. Options are those of ``sim.beacon.BeaconSim``."""

    def __init__(self, render_mode=None, **options):
        super().__init__(render_mode)
        self.sim = BeaconSim(**options)
        self.observation_space = spaces.Discrete(self.sim.n_states)
        self.action_space = spaces.Discrete(self.sim.n_actions)


class WalkerEnv(_SimEnv):
    """Vamplew's four-legged walker: obs = the two step counts and their difference in
    [-0.5, 0.5] (plus six encoder features with ``encoders=True``); 3 actions (both
    motors, left only, right only); ``info`` carries the true distance walked (mm).
    Options are those of ``sim.walker.WalkerSim``."""

    def __init__(self, render_mode=None, **options):
        super().__init__(render_mode)
        self.sim = WalkerSim(**options)
        self.observation_space = spaces.Box(-0.5, 0.5, shape=(self.sim.n_features,), dtype=np.float32)
        self.action_space = spaces.Discrete(self.sim.n_actions)


def register():
    """Register the environments with Gymnasium (once)."""
    for env_id, entry, steps in (("brickrl/LineFollow-v0", "LineFollowEnv", 5000),
                                 ("brickrl/BeaconSeek-v0", "BeaconSeekEnv", 500),
                                 ("brickrl/Walker-v0", "WalkerEnv", 400)):
        if env_id not in gym.registry:
            gym.register(env_id, entry_point="brickrl.sim.envs:" + entry, max_episode_steps=steps)
