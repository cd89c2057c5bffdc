"""The batched beacon search: N tracked robots and N tabular learners (Q-learning or
SOQ) in lockstep, as ``batch.BatchLineFollow`` is for the line follower (see there for
what is shared with the scalar engine and what is not: the random numbers).

Per robot, as ``sim.beacon.BeaconSim`` and ``core.tasks.beacon.BeaconTask``: a random
start clear of the walls and of the beacon, the slipping tracks' sub-steps, the IR
reading (``sensors.InfraredModel``: range, field of view, noise, the near quirk), the
state of heading and distance bins (and the two "not seen" states by the side last
seen), arrival by the reading, a crash at a wall. The learners keep their tables as
arrays: Q-learning's (states, actions) values; SOQ's best action, its value and the
tried mask per state, with ``UntriedFirst`` exploration.
"""

import math

import numpy as np

from brickrl.core.policies import EpsilonGreedy, UntriedFirst
from brickrl.core.qlearning import QLearning
from brickrl.core.soq import SOQ
from brickrl.core.tables import NO_ACTION
from brickrl.core.tasks.beacon import COMMANDS
from brickrl.sim.beacon import START_CLEAR_MM, BeaconSim
from brickrl.sim.sensors import InfraredModel

from .rows import EpisodeRow


def why_not(run):
    """Why the batched beacon cannot play this run, or None."""
    sim, agent = run.task, run.agent
    if type(sim) is not BeaconSim:
        return "not the simulated beacon search"
    w = sim.world
    t = w.timing
    if t.read_ms or t.drive_ms or t.ramp_dps2 or w.radius_skid:
        return "I/O time, ramps or radius skid"
    if type(w.infrared) is not InfraredModel or w.infrared.stick_after_ms:
        return "an IR model of its own or the sticking quirk"
    if agent.step_size.counts:
        return "a step size that counts visits"
    if type(agent) is QLearning and type(agent.policy) is EpsilonGreedy:
        return None
    if type(agent) is SOQ and type(agent.policy) is UntriedFirst:
        return None
    return "not Q-learning or SOQ"


class BatchBeacon:
    """N seeds of one beacon configuration, in lockstep (``runs``: their scalar ``Run`` s)."""

    def __init__(self, configs, runs):
        self.configs = configs
        run = runs[0]
        self.spec, self.sim = run.spec, run.task
        sim, world, robot = run.task, run.task.world, run.task.world.robot
        self.n = len(runs)
        self.max_steps = run.options["max_steps"]
        c0 = configs[0]
        self.plan = [(e, m) for e in range(c0.episodes)
                     for m in (["train"] + (["test"] if (e + 1) % c0.test_every == 0 else []))]
        period = sim.task.period_ms
        self.n_sub = max(1, int(math.ceil(period / world.substep_ms))) if robot.slip else 1
        dt = period / 1000.0 / self.n_sub
        speeds = np.array([robot.motors.speeds(l, r) for l, r in COMMANDS])
        self.sub_mm = speeds * dt * world._mm_per_deg  # (actions, 2) travel per sub-step
        self.slip, self.axle, self.eff = robot.slip, robot.axle_mm, robot.turn_efficiency
        self.period = period
        self.ir_at = robot.ir_sensor
        self.beacon_at = world.beacon_at
        self.ir = world.infrared
        index = sim.task.index
        self.n_seen = index.n_states
        h, d = index.parts
        self.h, self.d = (h.low, h._scale, h.bins), (d.low, d._scale, d.bins)
        self.d_size = d.size
        self.arrive = (sim.arrive_distance, sim.arrive_heading)
        self.walls, self.body = world.mat.walls, robot.body_radius_mm
        self.mat_size = (world.mat.width, world.mat.height)
        task = sim.task
        self.rewards = (task.arrival_reward, task.crash_cost, task.step_cost)
        agent = run.agent
        self.soq = type(agent) is SOQ
        self.agents = [r.agent for r in runs]
        self.alpha, self.gamma, self.policy = agent.step_size(1), agent.gamma, agent.policy
        n_states, n_actions = agent.n_states, agent.n_actions
        self.n_actions = n_actions
        if self.soq:
            self.V = np.array([r.agent.table.values for r in runs], dtype=float)
            self.B = np.array([list(r.agent.table.actions) for r in runs], dtype=np.int64)
            self.track_tried = agent.table.track_tried
            self.T = np.zeros((self.n, n_states, n_actions), dtype=bool)
            self.initial, self.one_step = agent.table.initial, agent.challenger == "one-step"
        else:
            self.Q = np.array([r.agent.table.values for r in runs], dtype=float)
            self.Q = self.Q.reshape(self.n, n_states, n_actions)
        self.rng = np.random.default_rng([c.seed for c in configs] + [0xBEAC0])

    def _observe(self, who, x, y, th, last_side):
        """(state, distance, heading, seen) of each robot's IR reading, and its last side."""
        ir, rng = self.ir, self.rng
        c, s = np.cos(th), np.sin(th)
        f, l = self.ir_at
        dx = self.beacon_at[0] - (x + c * f - s * l)
        dy = self.beacon_at[1] - (y + s * f + c * l)
        d_cm = np.hypot(dx, dy) / 10.0
        bearing = (np.degrees(np.arctan2(dy, dx) - th) + 180.0) % 360.0 - 180.0
        seen = (d_cm <= ir.max_range_cm) & (np.abs(bearing) <= ir.fov_deg)
        near = (d_cm < ir.near_quirk_cm) if ir.near_quirk_cm else np.zeros(len(x), dtype=bool)
        dn = np.where(near, ir.distance_noise * 5, ir.distance_noise)
        hn = np.where(near, ir.heading_noise * 4, ir.heading_noise)
        u = rng.random((2, len(x)))
        distance = np.clip(np.round(d_cm * 100.0 / ir.full_scale_cm + (u[0] - 0.5) * 2 * dn), 0, 100)
        heading = np.clip(np.round(-bearing / ir.degrees_per_unit + (u[1] - 0.5) * 2 * hn), -25, 25)
        last_side = np.where(seen, (heading >= 0).astype(np.int64), last_side)
        (hl, hs, hb), (dl, ds, db) = self.h, self.d
        i = np.clip(((heading - hl) * hs).astype(np.int64), 0, hb - 1)
        j = np.clip(((distance - dl) * ds).astype(np.int64), 0, db - 1)
        state = np.where(seen, i * self.d_size + j, self.n_seen + last_side)
        return state, distance, heading, seen, last_side

    def _choose(self, who, state, eps):
        n, rng = len(who), self.rng
        explore = rng.random(n) < eps
        if self.soq:
            best = self.B[who, state]
            untried = ~self.T[who, state] if self.track_tried else np.ones((n, self.n_actions), dtype=bool)
            pick = np.where(untried, rng.random((n, self.n_actions)), -1.0).argmax(axis=1)
            other = np.where(untried.any(axis=1), pick, rng.integers(0, self.n_actions, n))
            return np.where((best != NO_ACTION) & ~explore, best, other)
        values = self.Q[who, state]
        top = values.max(axis=1, keepdims=True)
        greedy = np.where(values == top, rng.random(values.shape), -1.0).argmax(axis=1)
        return np.where(explore, rng.integers(0, self.n_actions, n), greedy)

    def _learn(self, who, s, a, r, s2, terminated):
        alpha, gamma = self.alpha, self.gamma
        if self.soq:
            if self.track_tried:
                self.T[who, s, a] = True
            target = r + np.where(terminated, 0.0, gamma * self.V[who, s2])
            best, v = self.B[who, s], self.V[who, s]
            same = a == best
            estimate = self.initial + alpha * (target - self.initial) if self.one_step else target
            replace = ~same & ((best == NO_ACTION) | (estimate > v))
            self.V[who, s] = np.where(same, v + alpha * (target - v), np.where(replace, estimate, v))
            self.B[who, s] = np.where(replace, a, best)
            return
        target = r + np.where(terminated, 0.0, gamma * self.Q[who, s2].max(axis=1))
        q = self.Q[who, s, a]
        self.Q[who, s, a] = q + alpha * (target - q)

    def run(self):
        """Play every seed's plan; returns one list of ``EpisodeRow`` per seed."""
        for _ in self.stepper():
            pass
        return self.rows

    def stepper(self):
        """As ``BatchLineFollow.stepper``."""
        n, plan, rng = self.n, self.plan, self.rng
        rows = self.rows = [[] for _ in range(n)]
        pos, trained = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
        x, y, th = np.zeros(n), np.zeros(n), np.zeros(n)
        last_side, state, action = (np.zeros(n, dtype=np.int64) for _ in range(3))
        steps, ret = np.zeros(n, dtype=np.int64), np.zeros(n)
        eps, learning = np.zeros(n), np.zeros(n, dtype=bool)
        w_, h_ = self.mat_size
        margin = self.body + 50.0

        def reset(who):
            for i in who:
                learning[i] = plan[pos[i]][1] == "train"
                eps[i] = self.policy.epsilon_at(trained[i]) if learning[i] else 0.0
                trained[i] += learning[i]
            todo = who
            while len(todo):  # a start clear of the walls and START_CLEAR_MM from the beacon
                u = rng.random((len(todo), 3))
                x[todo] = margin + u[:, 0] * (w_ - 2 * margin)
                y[todo] = margin + u[:, 1] * (h_ - 2 * margin)
                th[todo] = (u[:, 2] - 0.5) * 2 * math.pi
                f, l = self.ir_at
                sx = x[todo] + np.cos(th[todo]) * f - np.sin(th[todo]) * l
                sy = y[todo] + np.sin(th[todo]) * f + np.cos(th[todo]) * l
                todo = todo[np.hypot(self.beacon_at[0] - sx, self.beacon_at[1] - sy) < START_CLEAR_MM]
            last_side[who] = rng.integers(0, 2, len(who))
            state[who], _, _, _, last_side[who] = self._observe(who, x[who], y[who], th[who], last_side[who])
            steps[who], ret[who] = 0, 0.0
            action[who] = self._choose(who, state[who], eps[who])

        every = np.arange(n)
        reset(every)
        live = np.ones(n, dtype=bool)
        n_live = n
        arrival, crash_cost, step_cost = self.rewards
        while live.any():
            stepped = n_live
            travel = self.sub_mm[action]
            for _ in range(self.n_sub):
                sl, sr = travel[:, 0], travel[:, 1]
                if self.slip:
                    u = rng.random((2, n))
                    sl, sr = sl * (1.0 - self.slip * u[0]), sr * (1.0 - self.slip * u[1])
                ds = (sl + sr) / 2.0
                dth = (sr - sl) / self.axle * self.eff
                straight = np.abs(dth) < 1e-9
                safe = np.where(straight, 1.0, dth)
                chord = np.where(straight, ds, 2.0 * ds / safe * np.sin(safe / 2.0))
                heading = th + np.where(straight, 0.0, dth / 2.0)
                x += chord * np.cos(heading)
                y += chord * np.sin(heading)
                th += dth
            th[:] = (th + math.pi) % (2 * math.pi) - math.pi
            s2, distance, hdg, seen, last_side[:] = self._observe(every, x, y, th, last_side)
            arrived = seen & (distance <= self.arrive[0]) & (np.abs(hdg) <= self.arrive[1])
            b = self.body
            crashed = self.walls & ~((x >= b) & (x <= w_ - b) & (y >= b) & (y <= h_ - b))
            reward = np.where(arrived, arrival, np.where(crashed, -crash_cost, -step_cost))
            terminated = arrived | crashed
            steps += 1
            ret += reward
            truncated = ~terminated & (steps >= self.max_steps)
            next_action = self._choose(every, s2, eps)
            who = np.flatnonzero(learning & live)
            if len(who):
                self._learn(who, state[who], action[who], reward[who], s2[who], terminated[who])
            state, action = s2, next_action
            ended = np.flatnonzero((terminated | truncated) & live)
            if len(ended):
                for i in ended:
                    episode, mode = plan[pos[i]]
                    metrics = self.spec.metrics({"arrived": bool(arrived[i]), "crashed": bool(crashed[i])})
                    metrics["truncated"] = not terminated[i]
                    rows[i].append(EpisodeRow(episode, mode, float(ret[i]), int(steps[i]), metrics))
                    pos[i] += 1
                live = pos < len(plan)
                again = ended[live[ended]]
                if len(again):
                    reset(again)
                n_live = int(live.sum())
            yield stepped
        self._finish(trained)

    def _finish(self, trained):
        """Leave each seed's agent with its learned table and counters."""
        for i, agent in enumerate(self.agents):
            table = agent.table
            if self.soq:
                table.values[:] = self.V[i].tolist()
                table.actions[:] = bytes(self.B[i].astype(np.uint8))
                if table.track_tried:
                    bits = (self.T[i].astype(np.int64) << np.arange(self.n_actions)).sum(axis=1)
                    for s in np.flatnonzero(bits):
                        for k in range(table.mask_bytes):
                            table.tried[s * table.mask_bytes + k] |= int(bits[s] >> (8 * k)) & 0xFF
            else:
                table.values[:] = self.Q[i].reshape(-1).tolist()
            agent.episodes = int(trained[i])
            agent.epsilon = agent.policy.epsilon_at(max(0, agent.episodes - 1))
