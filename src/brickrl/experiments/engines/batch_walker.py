"""The batched walker: N of Vamplew's walkers and their learners (linear Sarsa, or the
heuristic gait) in lockstep, as ``batch.BatchLineFollow`` is for the line follower (see
there for what is shared with the scalar engine and what is not: the random numbers).

Per robot, as ``sim.walker.WalkerSim`` and ``core.tasks.walker.WalkerTask``: the
symmetric start; each decision, both motors' jitter, the cranks' sub-steps (slippage
back to rest, phase lock, traction of the side with the lower feet), the height of the
front sensor, the contact sensors resetting the step counts, the noisy light reading
and its ``BrightnessChange`` reward, the observation (step counts, and with
``encoders`` the crank angles from the whole-degree encoders); an episode ends when the
robot or its sensor leaves the mat. Robots of both observations can share a batch: the
step-count features are those of the encoder observation with the six encoder features
at zero, which add nothing to a value and whose weights never move. ``PauseGait``
robots (the heuristic, Section 3.1) step beside the learners.

The mechanics and the light model come from each simulator's public views
(``WalkerWorld.front_light``, ``heading``, ``legs``); the learners' rules are
``LinearSarsa``'s (TD(0) or traces, a constant step size, epsilon-greedy).
"""

import math
from types import SimpleNamespace

import numpy as np

from brickrl.core import checks
from brickrl.core.policies import EpsilonGreedy
from brickrl.core.tasks.walker import BOTH, FULL, LEFT_ONLY, RIGHT_ONLY, BrightnessChange

from . import covers
from .batch_plans import BatchEngine, NumpyDraws
from ..runs.rows import EpisodeRow
from ..runs.schedule import plan

ENCODER_FEATURES = 9
"""Features of the widest observation (``WalkerTask`` with ``encoders``); a batch's inputs
are these and a constant 1 for the bias."""


def why_not(run):
    """Why the batched walker cannot play this run (a ``Run``), or None."""
    from brickrl.sim.walker import WalkerSim

    sim, agent = run.task, run.agent
    if type(sim) is not WalkerSim:
        return "not the simulated walker"
    if run.config.test_after != "every":
        return "tests after signs of improvement (a plan known only as it is played)"
    return covers.walker(run.view) or _why_not_sim(sim) or _why_not_agent(agent, run.view)


def _why_not_sim(sim):
    why = covers.walker_sim(sim)
    if why:
        return why
    task, world = sim.task, sim.world
    t = world.timing
    if t.read_ms or t.drive_ms or t.ramp_dps2:
        return "I/O time or ramps"
    if type(task.reward) is not BrightnessChange:
        return "a reward of its own"
    return None


def _why_not_agent(agent, view):
    why = covers.linear_sarsa(agent, view, (EpsilonGreedy,))
    if why:
        return why
    if view is not None and view.spec.get("kind") != "raw":
        return "features other than the raw observation"
    if agent.step_size.counts:
        return "not linear Sarsa with epsilon-greedy and a constant step size"
    return None


def from_runs(configs, runs):
    """The batch of a group of runs (``batch.make_batch``): one robot and learner per run."""
    for run in runs:
        why = why_not(run)
        if why is not None:
            raise ValueError("the batch engine cannot run this walker configuration ({}); use --engine "
                             "scalar".format(why))
    steps = runs[0].options["max_steps"]
    return BatchWalker([r.task for r in runs], [r.agent for r in runs], [plan(c) for c in configs],
                       {"train": steps, "test": steps}, [c.seed for c in configs], runs[0].spec)


class BatchWalker(BatchEngine):
    """N walkers in lockstep, each with its own plan of episodes (``from_runs`` builds one
    from a group of runs).

    Args:
        sims: one ``WalkerSim`` per robot, equal in all but their seed and ``encoders``.
        agents: per robot a ``LinearSarsa`` (equal settings, its own initial weights) or
            an int, the pause of a ``PauseGait`` heuristic.
        plans: per robot, its episodes as (episode, mode) pairs.
        max_steps: decisions before an episode is cut short, per mode ("train", "test").
        seeds: seed the batch's one NumPy generator.
        spec: the walker's ``TaskSpec`` (episode metrics).
        draws: where the random numbers come from (a ``NumpyDraws`` of ``seeds`` by default).
    """

    why_not = staticmethod(why_not)
    from_runs = staticmethod(from_runs)

    def __init__(self, sims, agents, plans, max_steps, seeds, spec, draws=None):
        if not sims or not len(sims) == len(agents) == len(plans):
            raise ValueError("a batch needs one simulator, agent and plan per robot")
        for sim in sims:
            why = _why_not_sim(sim)
            if why is not None:
                raise ValueError("the batched walker cannot run this simulator ({})".format(why))
        self.spec, self.n, self.plans, self.max_steps = spec, len(sims), plans, dict(max_steps)
        sim = sims[0]
        world, task = sim.world, sim.task
        shared = _settings(sim)
        for other in sims[1:]:
            if _settings(other) != shared or not _same_mat(other.mat, sim.mat):
                raise ValueError("a batch's walkers must share their mat, legs, light and task settings")
        legs = world.legs
        self.period = task.period_ms
        self.n_sub = max(1, int(math.ceil(self.period / world.substep_ms)))
        self.dt = self.period / 1000.0 / self.n_sub
        self.full = FULL / 100.0 * legs.max_speed_dps / legs.gear_ratio
        self.jitter = legs.speed_jitter
        self.slip = legs.slip_dps * (legs.brake_factor if world.stop_action == "brake" else 1.0) * self.dt
        self.lock, self.lock_step = legs.lock_deg, legs.lock_dps * self.dt
        self.legs = legs
        self.one_turn = self.full * (1.0 + self.jitter) * self.period / 1000.0 < 180.0
        light = world.front_light()
        self.mat = np.frombuffer(b"".join(light.rows), dtype=np.uint8).reshape(len(light.rows), -1)
        self.flat_mat = self.mat.reshape(-1)
        self.light = light
        self.heading = world.heading()
        self.sensor = world.robot.light_sensors["front"]
        self.mat_size = (world.mat.width, world.mat.height)
        self.start = sim.start_pose()
        self.max_count = float(task.max_count)
        self.k_angle = math.pi / 180.0 / task.gear_ratio
        self.dead_band = task.reward.dead_band
        self.encoders = np.array([s.task.encoders for s in sims])
        self.draws = draws or NumpyDraws(list(seeds) + [0x3A1C])
        self.every = np.arange(self.n)
        self._take_learners(sims, agents)

    def _take_learners(self, sims, agents):
        """The learners' rows of ``W`` (their initial weights, padded to the encoder
        observation) and their shared settings; the heuristic's pauses elsewhere."""
        self.agents = agents
        self.learner = np.array([not isinstance(a, int) for a in agents])
        self.pause = np.array([-1 if self.learner[i] else a for i, a in enumerate(agents)], dtype=np.int64)
        self.W = np.zeros((self.n, 3, ENCODER_FEATURES + 1))
        for a in agents:
            if isinstance(a, int):
                checks.count("pause", a, minimum=0)
        learners = [(sim, a) for sim, a in zip(sims, agents) if not isinstance(a, int)]
        for sim, a in learners:
            why = _why_not_agent(a, None)
            if why is not None or a.n_features != sim.n_features:
                raise ValueError("the batched walker cannot run this agent ({})".format(
                    why or "{} features for a task of {}".format(a.n_features, sim.n_features)))
            if _agent_settings(a) != _agent_settings(learners[0][1]):
                raise ValueError("a batch's learners must share their settings")
        self.Z = None
        if not learners:
            return
        first = learners[0][1]
        self.alpha, self.gamma, self.lam = first.step_size(1), first.gamma, first.lam
        self.accumulating = first.trace == "accumulating"
        self.policy = first.policy
        for i, a in enumerate(agents):
            if self.learner[i]:
                w = np.array(a.table.weights, dtype=float)
                self.W[i, :, :w.shape[1] - 1] = w[:, :-1]
                self.W[i, :, -1] = w[:, -1]
        self.Z = np.zeros_like(self.W) if self.lam else None

    # -- the steps ----------------------------------------------------------------------

    def _read(self, who, x, y, height):
        """The front sensor's readings (N,), as ``World.light``: the blurred mat at the
        spot's pixel (0 off the mat), darker with height, noise, then whole %."""
        light, (c, s) = self.light, self.heading
        rows, cols = self.mat.shape
        col = (x * light.px + c * light.forward_px - s * light.left_px).astype(np.int64)
        row = (y * light.px + s * light.forward_px + c * light.left_px).astype(np.int64)
        inside = (row >= 0) & (row < rows) & (col >= 0) & (col < cols)
        value = self.flat_mat.take(np.where(inside, row * cols + col, 0)) * inside
        if light.height_gain:
            value = value * np.maximum(0.0, 1.0 - light.height_gain * height)
        value = value + (self.draws.uniform("world", who, (len(x),)) - 0.5) * light.noise
        return np.floor(np.minimum(np.maximum(value, 0.0), 100.0) + 0.5)  # int(value + 0.5) in 0..100

    def _features(self, counts, angles, encoders):
        """(N, 10): step counts, their difference, the encoder features (zero without
        ``encoders``) and 1 for the bias, as ``WalkerTask.observe``; ``counts`` and
        ``angles`` are (2, N), left and right."""
        m = self.max_count
        left, right = np.minimum(counts, m) / m - 0.5
        out = np.zeros((counts.shape[1], ENCODER_FEATURES + 1))
        out[:, 0], out[:, 1], out[:, 2], out[:, -1] = left, right, (left - right) / 2.0, 1.0
        if encoders.any():
            ea, eb = np.round(angles) * self.k_angle  # the encoders read whole degrees; zero at the start
            for k, angle in enumerate((ea, eb, ea - eb)):
                out[:, 3 + 2 * k] = 0.5 * np.sin(angle)
                out[:, 4 + 2 * k] = 0.5 * np.cos(angle)
            out[~encoders, 3:ENCODER_FEATURES] = 0.0
        return out

    def _values(self, feats, who=None):
        """(N, 3) action values of the robots ``who`` (all by default)."""
        return np.einsum("naf,nf->na", self.W if who is None else self.W[who], feats)

    def _choose(self, who, values, eps, need=None):
        """Epsilon-greedy, ties broken at random (``EpsilonGreedy.select``), for the
        robots ``who`` (``need``: those whose scalar agent would act)."""
        tied = values == values.max(axis=1, keepdims=True)
        tie_break, explore, pick = self.draws.epsilon_greedy(who, tied, eps, need)
        greedy = np.where(tied, tie_break, -1.0).argmax(axis=1)
        return np.where(explore < eps, pick, greedy)

    def _gait(self, pressed, remaining, armed, pause):
        """``PauseGait.act`` for robots with these contact sensors ((2, M), left and right),
        gait state ((M, 2) arrays, updated in place) and pauses (M,): their actions."""
        for i in (0, 1):
            fire = pressed[i] & armed[:, i]
            armed[:, i] = np.where(fire, False, armed[:, i] | ~pressed[i])
            remaining[:, i] = np.where(fire & (remaining[:, 1 - i] == 0), pause, remaining[:, i])
        action = np.where(remaining[:, 0] > 0, RIGHT_ONLY, np.where(remaining[:, 1] > 0, LEFT_ONLY, BOTH))
        remaining -= remaining > 0
        return action

    def _advance(self, K, ON, both):
        """``WalkerWorld.advance`` over one decision for every robot, in radians: cranks
        ``K`` (2, N) in -pi..pi, motors ``ON`` (2, N), ``both`` on (N,). Returns the cranks
        after it (in -pi..pi), each crank's turn and the distance walked (N,), in mm."""
        rad = math.pi / 180.0
        rate, slip = self.full * self.dt * rad, self.slip * rad  # per sub-step
        lock, lock_step = self.lock * rad, self.lock_step * rad
        if self.jitter:
            u = self.draws.uniform("world", self.every, ON.shape)
            M = np.where(ON, rate * (1.0 + self.jitter * (2.0 * u - 1.0)), 0.0)
        else:
            M = np.where(ON, rate, 0.0)
        start, walked = K, np.zeros(K.shape[1])
        per_traction = 0.5 / self.legs.full_traction
        for _ in range(self.n_sub):
            # WalkerWorld._substep: an unpowered crank (which starts the decision wrapped)
            # slips back toward rest, never past it; powered and within the lock, both
            # turn at their mean and the gap closes.
            D = np.where(ON, M, np.minimum(np.maximum(-K, -slip), slip))
            gap = self._wrap(K[0] - K[1])
            locked = both & (np.abs(gap) < lock)
            if locked.any():
                mean = (D[0] + D[1]) / 2.0
                close = np.minimum(np.maximum(gap, -lock_step), lock_step) / 2.0
                D[0] = np.where(locked, mean - close, D[0])
                D[1] = np.where(locked, mean + close, D[1])
            # The side with the lower feet (the greater extension (1 - cos) / 2 at the
            # sub-step's middle) carries the body, by the opposite of its feet's motion:
            # crank (sin new - sin old) = 2 crank cos(middle) sin(turn / 2).
            mid = np.cos(K + D / 2.0)
            first = mid[0] <= mid[1]
            foot = np.minimum(mid[0], mid[1]) * np.sin(np.where(first, D[0], D[1]) / 2.0)
            walked += np.minimum(1.0, np.abs(mid[1] - mid[0]) * per_traction) * foot
            K = K + D
        return self._wrap(K), K - start, walked * (-2.0 * self.legs.crank_mm)

    def _wrap(self, angle):
        """Radians into -pi..pi; by one turn at most when a decision turns a crank less
        than half a turn (``self.one_turn``), so that -pi - pi .. 3 pi suffices."""
        if not self.one_turn:
            return (angle + math.pi) % (2 * math.pi) - math.pi
        turn = 2 * math.pi
        return np.where(angle >= math.pi, angle - turn, np.where(angle < -math.pi, angle + turn, angle))

    def _learn(self, who, feats, a, reward, q_next, terminated):
        """One ``LinearSarsa`` update of each robot in ``who``."""
        feats, a, reward, q_next, terminated = feats[who], a[who], reward[who], q_next[who], terminated[who]
        W = self.W
        q = np.einsum("nf,nf->n", W[who, a], feats)
        step = self.alpha * (reward + np.where(terminated, 0.0, self.gamma * q_next) - q)
        if self.Z is None:
            W[who, a] += step[:, None] * feats
            return
        Z = self.Z
        Z[who] *= self.gamma * self.lam
        if self.accumulating:
            Z[who, a] += feats
        else:
            Z[who, a] = np.where(feats != 0, feats, Z[who, a])
        W[who] += step[:, None, None] * Z[who]
        Z[who[terminated]] = 0.0

    def stepper(self):
        """Play the plans one lockstep step per ``next``, which returns the robots that
        stepped; the rows so far are ``self.rows``, and per row the number of
        decisions of each action, ``self.actions``."""
        n, plans = self.n, self.plans
        self.rows, self.actions = [[] for _ in range(n)], [[] for _ in range(n)]
        # Per side (left, right) and robot: crank (radians, -pi..pi) and motor (degrees)
        # angles K and A, step counts C.
        r = SimpleNamespace(pos=np.zeros(n, dtype=np.int64), trained=np.array(
                                [a.episodes if self.learner[i] else 0 for i, a in enumerate(self.agents)],
                                dtype=np.int64),
                            x=np.zeros(n), y=np.zeros(n), distance=np.zeros(n), height=np.zeros(n),
                            bright=np.zeros(n), ret=np.zeros(n), K=np.zeros((2, n)), A=np.zeros((2, n)),
                            C=np.zeros((2, n)), steps=np.zeros(n, dtype=np.int64),
                            counts=np.zeros((n, 3), dtype=np.int64), eps=np.zeros(n),
                            learning=np.zeros(n, dtype=bool), limit=np.zeros(n, dtype=np.int64),
                            remaining=np.zeros((n, 2), dtype=np.int64), armed=np.ones((n, 2), dtype=bool),
                            action=np.zeros(n, dtype=np.int64), feats=np.zeros((n, ENCODER_FEATURES + 1)))
        gait, every = np.flatnonzero(~self.learner), np.arange(n)
        self._reset(r, every)
        live, n_live = np.ones(n, dtype=bool), n
        while live.any():
            stepped = n_live
            reward, terminated, nf = self._step_task(r, every)
            truncated = ~terminated & (r.steps >= r.limit)
            # The learners: act on the next features, then learn (the Sarsa order).
            q_next = self._values(nf)
            next_action = self._choose(every, q_next, r.eps, ~terminated)
            if len(gait):
                next_action[gait] = self._gait_actions(r, gait)
            who = np.flatnonzero(r.learning & live)
            if len(who):
                self._learn(who, r.feats, r.action, reward, q_next[every, next_action], terminated)
            r.feats, r.action = nf, next_action
            ended = np.flatnonzero((terminated | truncated) & live)
            if len(ended):
                self._record(r, ended, terminated)
                live = r.pos < np.array([len(p) for p in plans])
                again = ended[live[ended]]
                if len(again):
                    self._reset(r, again)
                n_live = int(live.sum())
            yield stepped
        self._finish(r.trained)

    def _touch(self, k):
        """Whether each crank is within the contact window of rest (cranks stay in -pi..pi)."""
        return np.abs(k) <= self.legs.contact_deg * (math.pi / 180.0)

    def _gait_actions(self, r, ids):
        """The heuristic robots ``ids``' next actions, from their contact sensors."""
        remaining, armed = r.remaining[ids], r.armed[ids]
        out = self._gait(self._touch(r.K[:, ids]), remaining, armed, self.pause[ids])
        r.remaining[ids], r.armed[ids] = remaining, armed
        return out

    def _reset(self, r, who):
        """Start the robots ``who``'s next episodes (their plans' next): at rest at the
        start, the first reading and action."""
        self.draws.begin(who)
        for i in who:
            mode = self.plans[i][r.pos[i]][1]
            r.learning[i] = mode == "train" and self.learner[i]
            r.eps[i] = self.policy.epsilon_at(r.trained[i]) if r.learning[i] else 0.0
            r.trained[i] += mode == "train"
            r.limit[i] = self.max_steps[mode]
        r.x[who], r.y[who] = self.start[0], self.start[1]
        for v in (r.distance, r.height, r.ret):
            v[who] = 0.0
        r.K[:, who] = r.A[:, who] = r.C[:, who] = 0.0
        r.steps[who], r.counts[who] = 0, 0
        r.remaining[who], r.armed[who] = 0, True
        if self.Z is not None:
            self.Z[who] = 0.0
        r.bright[who] = self._read(who, r.x[who], r.y[who], r.height[who])
        r.feats[who] = self._features(r.C[:, who], r.A[:, who], self.encoders[who])
        r.action[who] = self._choose(who, self._values(r.feats[who], who), r.eps[who])
        walking = who[~self.learner[who]]
        if len(walking):
            r.action[walking] = self._gait_actions(r, walking)

    def _step_task(self, r, every):
        """Every robot's decision (``WalkerTask.step`` over ``WalkerWorld``, then
        ``WalkerSim.episode_over``): (reward, terminated, next features)."""
        legs, (c, s) = self.legs, self.heading
        ON = np.stack([r.action != RIGHT_ONLY, r.action != LEFT_ONLY])
        r.counts[every, r.action] += 1
        r.K, turned, walked = self._advance(r.K, ON, ON[0] & ON[1])
        r.A += turned * (legs.gear_ratio / (math.pi / 180.0))  # radians to motor degrees
        r.distance += walked
        r.x += walked * c
        if s:
            r.y += walked * s
        r.height[:] = legs.crank_mm * (1.0 - np.cos(r.K)).max(axis=0)  # 2 crank (1 - cos) / 2
        r.C = np.where(self._touch(r.K), 0.0, r.C + ON)
        value = self._read(every, r.x, r.y, r.height)
        change = value - r.bright
        reward = np.where(change > self.dead_band, 1.0, np.where(change < -self.dead_band, -1.0, 0.0))
        r.bright[:] = value
        # WalkerSim.episode_over: the centre and the front sensor both on the mat, as bounds
        # on the centre (the body never turns).
        (pf, pl), (w_, h_) = self.sensor, self.mat_size
        ox, oy = c * pf - s * pl, s * pf + c * pl
        terminated = (r.x < max(0.0, -ox)) | (r.x > min(w_, w_ - ox)) | (r.y < max(0.0, -oy)) \
            | (r.y > min(h_, h_ - oy))
        r.steps += 1
        r.ret += reward
        return reward, terminated, self._features(r.C, r.A, self.encoders)

    def _record(self, r, ended, terminated):
        """The rows of the episodes of robots ``ended``, and their plans' next."""
        seconds = r.steps * self.period / 1000.0  # WalkerSim.info's time_ms / 1000
        for i in ended:
            episode, mode = self.plans[i][r.pos[i]]
            metrics = self.spec.metrics({"distance_mm": float(r.distance[i]),
                                         "speed_mm_s": float(r.distance[i] / seconds[i])})
            metrics["truncated"] = not terminated[i]
            self.rows[i].append(EpisodeRow(episode, mode, float(r.ret[i]), int(r.steps[i]), metrics))
            self.actions[i].append(r.counts[i].tolist())
            r.pos[i] += 1

    def _finish(self, trained):
        """Leave each learner with its learned weights and counters."""
        for i, agent in enumerate(self.agents):
            if not self.learner[i]:
                continue
            f = agent.n_features
            for row, w in zip(agent.table.weights, self.W[i].tolist()):
                row[:] = w[:f] + w[-1:]
            agent.episodes = int(trained[i])
            agent.epsilon = agent.policy.epsilon_at(max(0, agent.episodes - 1))


def _settings(sim):
    """What the robots of one batch must share (their mats: ``_same_mat``)."""
    task, world = sim.task, sim.world
    mat = world.mat
    return ((mat.name, mat.cache_key, mat.width, mat.height, mat.mm_per_px), world.legs,
            world.front_light()[1:], world.heading(), world.stop_action, world.substep_ms, task.period_ms,
            task.max_count, task.gear_ratio, task.reward.dead_band, sim.start_pose())


def _same_mat(a, b):
    """Two mats of equal ``_settings``: the same object, the same built-in (its digest),
    or custom ones of equal images."""
    return a is b or a.cache_key is not None or np.array_equal(a.reflectance, b.reflectance)


def _agent_settings(agent):
    return (agent.step_size.to_dict(), agent.gamma, agent.lam, agent.trace, agent.policy.to_dict())
