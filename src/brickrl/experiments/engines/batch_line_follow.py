"""The batched engine (``engine = "batch"``): many seeds of one configuration in lockstep.

N simulated line followers and N independent linear Sarsa learners (one per seed)
advance together, one NumPy operation per quantity for all of them; a robot whose
episode ends is reset at once (its next episode, or its test) while the others go on.
What it shares with the scalar engine, per seed: the task (its mat, its start pose,
its calibration, measured by the scalar simulator of that seed), the agent's initial
weights (built by the registry from the run's generator), the exploration schedule,
the episode plan (a test after every ``test_every`` training episodes), the physics
(the same exact arcs, the same blurred mat, the same truth maps and rules) and the
learning rules (``LinearSarsa``'s TD(0) and traces, raw or tile-coded readings).

What it does not reproduce bit for bit: the random numbers. Noise, start jitter,
exploration and tie-breaking come from one NumPy generator seeded by the runs'
seeds, not from each run's own ``Random`` and ``random.Random``, so a seed's episodes
are other samples of the same process; statistics over seeds agree (tested, and
``benchmarks/batch_vs_scalar.py`` compares 20 seeds), single episodes do not. Every draw
goes through a draw source (``batch_plans.NumpyDraws``) that names the scalar generator
it stands for; one that hands each robot its scalar run's own numbers makes the batch
play the scalar engine's episodes (tests/experiments/test_batch_differential.py). Runs
it makes are marked ``engine: "batch"`` in their configuration.

Covered: the simulated line follower (ideal timing, a robot without slip, a built-in
reward) with ``linear-sarsa`` under an epsilon-greedy policy; ``supports`` says so.
"""

import dataclasses
import math
import os
import time
from types import SimpleNamespace

import numpy as np

from brickrl.core.policies import EpsilonGreedy
from brickrl.core.tasks.line_follow import ON_TRACK_THRESHOLD, forward_on_track, on_track
from brickrl.sim.kinematics import drive, wrapped
from brickrl.sim.track import CELL_MM

from . import covers
from .batch_plans import BatchEngine, NumpyDraws, Plans
from ..runs.lock import lock_dir
from ..runs.run import Run, resolved, summarize
from ..runs.rundir import atomic_json, check_dir, new_identity, prepare_dir, write_rows


def supports(config):
    """Whether the batched engine can play runs of ``config`` (a ``RunConfig``)."""
    if config.robot is not None:
        return False
    try:
        run = Run(dataclasses.replace(config, engine="scalar"))
    except ValueError:
        return False
    return any(engine.why_not(run) is None for engine in _engines())


def _runs(configs):
    """The scalar runs of a batch's configs (equal but for their seeds)."""
    if not configs:
        raise ValueError("a batch needs at least one run")
    base = dict(configs[0].to_dict(), seed=0)
    for c in configs:
        if dict(c.to_dict(), seed=0) != base:
            raise ValueError("a batch's runs must differ only in their seeds")
    return [Run(dataclasses.replace(c, engine="scalar")) for c in configs]


def _engines():
    """The batched engines (each a ``BatchEngine``)."""
    from .batch_beacon import BatchBeacon
    from .batch_walker import BatchWalker

    return BatchWalker, BatchBeacon, BatchLineFollow


def make_batch(configs):
    """The batched engine for these runs: the first that can play them, else
    ``BatchLineFollow`` (whose constructor says why it cannot)."""
    runs = _runs(configs)
    for engine in _engines():
        if engine.why_not(runs[0]) is None:
            return engine.from_runs(configs, runs)
    return BatchLineFollow(configs, runs)


def _why_not(run):
    sim, agent = run.task, run.agent
    why = covers.line_follow(run.view) or covers.linear_sarsa(agent, run.view, (EpsilonGreedy,))
    if why:
        return why
    t = sim.world.timing
    if t.read_ms or t.drive_ms or t.ramp_dps2 or sim.world.robot.slip or sim.world.height_gain:
        return "I/O time, ramps, slip or height"
    if run.config.test_after != "every":
        return "tests after signs of improvement (a plan known only as it is played)"
    if sim.task.reward not in (on_track, forward_on_track):
        return "a reward of its own"
    if agent.step_size.counts:
        return "not linear Sarsa with epsilon-greedy and a constant step size"
    return None


class BatchLineFollow(BatchEngine):
    """N seeds of one line-follow configuration, in lockstep.

    Args:
        configs: ``RunConfig`` s equal but for their seeds.
        runs: their scalar ``Run`` s (built from the configs when not given).
        draws: where the random numbers come from (a ``NumpyDraws`` by default).
    """

    why_not = staticmethod(_why_not)

    def __init__(self, configs, runs=None, draws=None):
        runs = runs or _runs(configs)
        self.configs = configs
        for run in runs:
            why = _why_not(run)
            if why is not None:
                raise ValueError("the batch engine cannot run this configuration ({}): it runs the "
                                 "simulated line-follow and walker with linear-sarsa and beacon with "
                                 "q-learning or soq; use --engine scalar".format(why))
        run = runs[0]
        self.spec = run.spec
        self.sim = run.task
        self.n = len(runs)
        self.max_steps = run.options["max_steps"]
        self._take_task(runs)
        self._take_learners(runs)
        self.draws = draws or NumpyDraws([c.seed for c in configs] + [0xBA7C4])

    def _take_task(self, runs):
        """The task's constants: motion per action, the mat, the sensors, the truth's maps,
        each seed's calibration."""
        sim = self.sim
        world, track = sim.world, sim.track
        period = sim.task.period_ms
        dps = [world.robot.motors.speeds(l, r) for l, r in sim.task.commands]
        seen, truth = world.arrays(), track.arrays()
        mm = seen["mm_per_deg"]
        rob = world.robot
        # Each action's move in the robot's frame (kinematics.drive from the origin): the
        # steps turn it by the heading (the same motion, rounded another way).
        moves = [drive(0.0, 0.0, 0.0, left * (period / 1000.0) * mm, right * (period / 1000.0) * mm, 1, 0.0,
                       None, rob.axle_mm, rob.turn_efficiency, world.radius_skid) for left, right in dps]
        self.dx, self.dy, self.dth = (np.array(v) for v in zip(*moves))
        self.mat = seen["light"]
        self.flat_mat = self.mat.reshape(-1)
        self.px = seen["px_per_mm"]
        self.lights = [seen["light_sensors_px"]["left"], seen["light_sensors_px"]["right"]]
        self.noise = seen["light_noise"]
        # Calibration.scale's (raw - mid) / span, from each seed's samples.
        self.mid = np.array([(r.task.calibration.light + r.task.calibration.dark) / 2.0 for r in runs])
        self.span = np.array([float(r.task.calibration.light - r.task.calibration.dark) for r in runs])
        self.clip = sim.task.calibration.clip
        (f1, l1), (f2, l2) = rob.light_sensors["left"], rob.light_sensors["right"]
        self.truth_at = ((f1 + f2) / 2.0, (l1 + l2) / 2.0)
        self.arc = truth["arc"].reshape(-1)
        self.dist = truth["dist"].reshape(-1)
        self.t_rows, self.t_cols = truth["arc"].shape
        self.width, self.length = track.width, track.length
        self.mat_size = (world.mat.width, world.mat.height)
        self.start = sim.start_pose()
        self.jitter = sim.start_jitter
        self.forward_only = sim.task.reward is forward_on_track

    def _take_learners(self, runs):
        """The learners: each seed's initial weights, one schedule."""
        run = runs[0]
        agent = run.agent
        self.kind = run.view.spec["kind"]
        if self.kind == "tiles":
            from brickrl.core.features import TileCoder

            self.coder = TileCoder.from_dict(run.view.spec["coder"])
            self.shifts = np.array([[(t * (2 * d + 1)) % self.coder.tilings / float(self.coder.tilings)
                                     for d in range(2)] for t in range(self.coder.tilings)])
        self.n_features = agent.n_features
        self.W = np.array([r.agent.table.weights for r in runs], dtype=float)  # (N, A, F + 1)
        self.Z = np.zeros_like(self.W) if agent.lam else None
        self.alpha, self.gamma, self.lam = agent.step_size(1), agent.gamma, agent.lam
        self.accumulating = agent.trace == "accumulating"
        self.policy = agent.policy
        self.agents = [r.agent for r in runs]

    # -- the steps ----------------------------------------------------------------------

    def _read(self, who, x, y, c, s):
        """Both sensors' calibrated readings, (N, 2), as ``World.light`` and ``Calibration``."""
        u = self.draws.uniform("world", who, (2, len(x)))
        obs = (self.light(x, y, c, s, u) - self.mid[who, None]) / self.span[who, None]
        return np.clip(obs, -0.5, 0.5) if self.clip else obs

    def light(self, x, y, c, s, u):
        """Both light sensors' readings, (N, 2), of robots at (x, y) heading (c, s) with the
        uniform draws ``u`` (2, N): ``sensors.light_reading`` vectorised (no height term)."""
        out = np.empty((len(x), 2))
        rows, cols = self.mat.shape
        noise = (u - 0.5) * self.noise
        for k, (f, l) in enumerate(self.lights):
            col = (x * self.px + c * f - s * l).astype(np.int64)
            row = (y * self.px + s * f + c * l).astype(np.int64)
            inside = (row >= 0) & (row < rows) & (col >= 0) & (col < cols)
            at = np.clip(row, 0, rows - 1) * cols + np.clip(col, 0, cols - 1)
            value = self.flat_mat.take(at) * inside + noise[k]  # off the mat: nothing reflects
            # 0 below 0, 100 above 100, else rounded half up: int(value + 0.5)
            out[:, k] = np.floor(np.clip(value, 0.0, 100.0) + 0.5)
        return out

    def look(self, x, y, c, s, at_s, at_x, at_y, progress):
        """``line_follow.look`` vectorised, at the truth point of robots at (x, y) heading
        (c, s): (on the line, located, arc s, point x, point y, progress, lap where located)."""
        L, width = self.length, self.width
        px, py, arc, d = self._locate(x, y, c, s)
        near = d <= width
        delta = np.where(near, (np.where(near, arc, 0.0) - at_s + L / 2) % L - L / 2, 0.0)
        counts = near & ((delta <= 0) | (delta <= math.pi / 2 * np.hypot(px - at_x, py - at_y) + width))
        progress = progress + np.where(counts, delta, 0.0)
        return d <= width / 2, near, arc, px, py, progress, progress >= L

    def _locate(self, x, y, c, s):
        f, l = self.truth_at
        px = x + c * f - s * l
        py = y + s * f + c * l
        cx = np.clip((px / CELL_MM).astype(np.int64), 0, self.t_cols - 1)
        cy = np.clip((py / CELL_MM).astype(np.int64), 0, self.t_rows - 1)
        k = cy * self.t_cols + cx
        return px, py, self.arc[k], self.dist[k]

    def _features(self, obs):
        """(N, F + 1) inputs with the bias last (raw), or (N, tilings) active tiles (tiles)."""
        if self.kind == "raw":
            return np.concatenate([obs, np.ones((len(obs), 1))], axis=1)
        coder = self.coder
        cells = np.clip((obs - np.array(coder.lows)) * np.array(coder.scales), 0.0, float(coder.tiles))
        idx = (cells[:, None, :] + self.shifts[None, :, :]).astype(np.int64)  # (N, tilings, 2)
        first = np.arange(coder.tilings)[None, :] * coder.per_tiling
        return first + idx[:, :, 0] * (coder.tiles + 1) + idx[:, :, 1]

    def _values(self, feats, who):
        W = self.W[who]
        if self.kind == "raw":
            return np.einsum("naf,nf->na", W, feats)
        tiles = np.broadcast_to(feats[:, None, :], (len(who), W.shape[1], feats.shape[1]))
        gathered = np.take_along_axis(W, tiles, axis=2)
        return gathered.sum(axis=2) + W[:, :, -1]

    def _choose(self, who, values, eps, need=None):
        """Epsilon-greedy, ties broken at random (``EpsilonGreedy.select``), for the
        robots ``who`` (``need``: those whose scalar agent would act)."""
        tied = values == values.max(axis=1, keepdims=True)
        tie_break, explore, pick = self.draws.epsilon_greedy(who, tied, eps, need)
        greedy = np.where(tied, tie_break, -1.0).argmax(axis=1)
        return np.where(explore < eps, pick, greedy)

    def stepper(self):
        """Play the plans one lockstep step per ``next``, which returns the robots that
        stepped; the rows so far are ``self.rows``."""
        n, L = self.n, self.length
        plans = Plans(self.configs, self.spec, self.policy)
        self.rows = plans.rows
        r = SimpleNamespace(x=np.zeros(n), y=np.zeros(n), th=np.zeros(n), progress=np.zeros(n), best=np.zeros(n),
                            at_s=np.zeros(n), at_x=np.zeros(n), at_y=np.zeros(n), start_s=np.zeros(n),
                            on_line=np.ones(n, dtype=bool), lap=np.zeros(n, dtype=bool),
                            steps=np.zeros(n, dtype=np.int64), ret=np.zeros(n),
                            sensed=np.zeros(n, dtype=np.int64),  # decisions on the line by the robot's test
                            feats=None, action=np.zeros(n, dtype=np.int64))
        self._reset(r, plans, np.arange(n))
        # Every robot steps every time (whole arrays, no gathers); one whose plan is
        # done is no longer recorded and no longer learns.
        every = np.arange(n)
        while plans.live.any():
            stepped = plans.n_live
            a = r.action
            obs, reward, terminated = self._step_task(r, every)
            truncated = ~terminated & (r.steps >= self.max_steps)
            # The learners: act on the next features, then learn (the Sarsa order).
            nf = self._features(obs)
            q_next = self._values(nf, every)
            next_action = self._choose(every, q_next, plans.eps, ~terminated)
            self._learn(plans.learning & plans.live, r.feats, a, reward, q_next[every, next_action], terminated)
            r.feats[:] = nf
            r.action = next_action
            ended = np.flatnonzero((terminated | truncated) & plans.live)
            if len(ended):
                again = plans.end(ended, r.ret, r.steps, terminated, lambda i: {
                    "progress": r.progress[i] / L, "best_progress": r.best[i] / L,
                    "bends": self.sim.track.bends_before(float(r.best[i]), float(r.start_s[i])),
                    "lap": bool(r.lap[i]), "on_track_decisions": int(r.sensed[i])})
                if len(again):
                    self._reset(r, plans, again)
            yield stepped
        self._finish(plans.trained)

    def _reset(self, r, plans, who):
        """Start the robots ``who``'s next episodes: the jittered start pose, the truth,
        the first readings and actions."""
        plans.start(who)
        self.draws.begin(who)
        x0, y0, th0 = self.start
        mm, deg = self.jitter
        u = self.draws.uniform("start", who, (len(who), 3), axis=0)
        r.x[who] = x0 + (u[:, 0] - 0.5) * 2 * mm
        r.y[who] = y0 + (u[:, 1] - 0.5) * 2 * mm
        r.th[who] = th0 + np.radians((u[:, 2] - 0.5) * 2 * deg)
        c, s = np.cos(r.th[who]), np.sin(r.th[who])
        px, py, arc, _ = self._locate(r.x[who], r.y[who], c, s)
        r.progress[who] = r.best[who] = 0.0
        r.on_line[who], r.lap[who] = True, False
        r.at_s[who], r.at_x[who], r.at_y[who], r.start_s[who] = arc, px, py, arc
        r.steps[who], r.ret[who], r.sensed[who] = 0, 0.0, 0
        if self.Z is not None:
            self.Z[who] = 0.0
        f = self._features(self._read(who, r.x[who], r.y[who], c, s))
        if r.feats is None:
            r.feats = np.zeros((self.n,) + f.shape[1:], dtype=f.dtype)
        r.feats[who] = f
        r.action[who] = self._choose(who, self._values(f, who), plans.eps[who])

    def _step_task(self, r, every):
        """Every robot's step of the task (``LineFollowTask.step``, ``LineFollowSim``'s
        truth, ``episode_over``): (calibrated readings, reward, terminated)."""
        a = r.action
        c, s = np.cos(r.th), np.sin(r.th)
        dx, dy = self.dx[a], self.dy[a]
        r.x += dx * c - dy * s
        r.y += dx * s + dy * c
        r.th[:] = wrapped(r.th + self.dth[a])
        c, s = np.cos(r.th), np.sin(r.th)
        obs = self._read(every, r.x, r.y, c, s)
        on = obs.sum(axis=1) < ON_TRACK_THRESHOLD
        r.sensed += on
        reward = (on & (a == 0) if self.forward_only else on).astype(float)
        # The truth (LineFollowSim._update_truth), for every robot at once.
        r.on_line[:], near, arc, px, py, r.progress[:], laps = self.look(r.x, r.y, c, s, r.at_s, r.at_x, r.at_y,
                                                                         r.progress)
        np.copyto(r.at_s, arc, where=near)
        np.copyto(r.at_x, px, where=near)
        np.copyto(r.at_y, py, where=near)
        np.maximum(r.best, r.progress, out=r.best)
        np.copyto(r.lap, laps, where=near)
        w_, h_ = self.mat_size
        terminated = ~((r.x >= 0) & (r.x <= w_) & (r.y >= 0) & (r.y <= h_)) | r.lap
        r.steps += 1
        r.ret += reward
        return obs, reward, terminated

    def _learn(self, learn, feats, a, reward, q_next, terminated):
        """One update of each robot where ``learn``."""
        who = np.flatnonzero(learn)
        if not len(who):
            return
        feats, a, reward, q_next, terminated = feats[who], a[who], reward[who], q_next[who], terminated[who]
        W = self.W
        q = self._values(feats, who)[np.arange(len(who)), a]
        target = reward + np.where(terminated, 0.0, self.gamma * q_next)
        step = self.alpha * (target - q)
        if self.Z is None:
            if self.kind == "raw":
                W[who, a] += step[:, None] * feats
            else:
                rows = np.repeat(who, feats.shape[1])
                W[rows, np.repeat(a, feats.shape[1]), feats.reshape(-1)] += np.repeat(step, feats.shape[1])
                W[who, a, -1] += step
            return
        Z = self.Z
        Z[who] *= self.gamma * self.lam
        if self.kind == "raw":
            x = feats
            if self.accumulating:
                Z[who, a] += x
            else:
                Z[who, a] = np.where(x != 0, x, Z[who, a])
        else:
            k = feats.shape[1]
            rows, acts, cols = np.repeat(who, k), np.repeat(a, k), feats.reshape(-1)
            if self.accumulating:
                np.add.at(Z, (rows, acts, cols), 1.0)
                Z[who, a, -1] += 1.0
            else:
                Z[rows, acts, cols] = 1.0
                Z[who, a, -1] = 1.0
        W[who] += step[:, None, None] * Z[who]
        Z[who[terminated]] = 0.0

    def _finish(self, trained):
        """Leave each seed's agent with its learned weights and counters."""
        for i, agent in enumerate(self.agents):
            for row, values in zip(agent.table.weights, self.W[i].tolist()):
                row[:] = values
            agent.episodes = int(trained[i])
            agent.epsilon = agent.policy.epsilon_at(max(0, agent.episodes - 1))


def _keep(run_dir, config, rows, agent, summary, used):
    """One batch run's directory, as the trainer writes one (identity, lock, store)."""
    from brickrl.core.store import Store

    with lock_dir(run_dir, "run directory {}".format(run_dir)):
        check_dir(run_dir, config, False)
        identity = new_identity(config)
        prepare_dir(run_dir, config, False, {"identity": identity, "resolved": used})
        write_rows(run_dir, rows)
        store = Store(os.path.join(run_dir, "agent.store"), agent, agent.rng, strategy=config.store,
                      identity=identity)
        store.open()
        store.save()
        atomic_json(os.path.join(run_dir, "summary.json"), summary)
        atomic_json(os.path.join(run_dir, "status.json"), {"status": "complete"})


def train_batch(configs, run_dirs=None, db=None, resume=False):
    """Train runs of one configuration (differing in seeds) on the batched engine and
    keep them as the trainer does: each run's directory (``config.json``,
    ``episodes.jsonl``, ``agent.store``, ``summary.json``, ``status.json``) and its
    database rows, by the run-directory and database functions the trainer uses.
    Returns the summaries, marked ``"engine": "batch"``.

    Raises:
        ValueError: a configuration the batch cannot run, runs differing in more than
            their seeds, ``resume`` (a batch run is played whole), a run directory that
            holds a run.
    """
    if resume:
        raise ValueError("a batch run cannot be resumed: run it again, or use --engine scalar")
    configs = [dataclasses.replace(c, engine="batch").check() for c in configs]
    run_dirs = list(run_dirs) if run_dirs is not None else [None] * len(configs)
    for config, run_dir in zip(configs, run_dirs):
        if run_dir is not None:
            check_dir(run_dir, config, False)
    start = time.time()
    batch = make_batch(configs)
    rows_per_seed = batch.run()
    seconds = (time.time() - start) / len(configs)
    used = resolved(Run(configs[0]))  # the same for every seed
    summaries = []
    for config, run_dir, rows, agent in zip(configs, run_dirs, rows_per_seed, batch.agents):
        summary = summarize(config, rows)
        summary["seconds"] = round(seconds, 3)
        summary["engine"] = "batch"
        if db:  # the database first, as the trainer does: if it fails, no run directory is touched
            run_id = db.start_run(config.task, config.agent, config.seed, config.to_dict(), run_dir)
        if run_dir is not None:
            _keep(run_dir, config, rows, agent, summary, used)
        if db:
            db.add_episodes(run_id, rows)
            db.finish_run(run_id, summary)
        summaries.append(summary)
    return summaries
