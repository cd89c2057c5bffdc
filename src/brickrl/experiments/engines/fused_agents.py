"""The fused agents: ``LinearSarsa``, ``QLearning`` and ``SOQ`` acting and learning over
a fused course (``fused.py``, ``fused_walker.py``), in ``core.run_episode``'s order.

A course is a generator: sent an action, it yields (observation, reward, terminated),
the task's step. Each loop here is the agent's ``act`` and ``learn`` with the checks
left out (``fused_loop`` checked the agent once) and its generator (``core.rng.Random``)
stepped on whole words (``words``, its state in four locals): the same draws, the same
updates, by the agents' own rules (``core.agent.td_target``, ``moved``,
``core.soq.update_best``, ``core.linear_sarsa.traced_step``, ``LinearApproximator``'s sums
unrolled: ``linear_kernels``) and the policy's (``words.epsilon_greedy``), each inlined
(``inline``). It returns (return, steps, terminated).
"""

import functools

from brickrl.core.agent import moved, td_target
from brickrl.core.linear_sarsa import traced_step
from brickrl.core.soq import update_best
from brickrl.core.tables import NO_ACTION, mark_tried

from . import inline
from .linear_kernels import kernels
from .words import below, epsilon_greedy, word


def linear_sarsa3(course, agent, feats, max_steps, greedy_mode):
    """``LinearSarsa`` of three actions over ``course``, from features ``feats``."""
    return _linear_sarsa3_for(agent.n_features)(course, agent, feats, max_steps, greedy_mode)


@functools.lru_cache(maxsize=None)
def _linear_sarsa3_for(n):
    """``_linear_sarsa3`` compiled with ``n`` features' kernels inlined."""
    values_of, value, step_along = kernels(n)
    return inline.inlined(_linear_sarsa3, values_of=values_of, value=value, step_along=step_along,
                          epsilon_greedy=epsilon_greedy, below=below, word=word, td_target=td_target)


def _linear_sarsa3(course, agent, feats, max_steps, greedy_mode):
    values_of, value, step_along = kernels(agent.n_features)
    weights = agent.table.weights
    w_a, w_b, w_c = weights  # the agent's own rows, updated in place
    gamma, lam = agent.gamma, agent.lam
    decay, accumulating = agent.gamma * agent.lam, agent.trace == "accumulating"
    alpha = None if agent.step_size.counts else agent.step_size(1)
    eps_words = 0 if greedy_mode else agent.epsilon * 4294967296.0
    learn, send = not greedy_mode, course.send
    g0, g1, g2, g3 = agent.rng.getstate()
    values = values_of(w_a, w_b, w_c, feats)
    action, g0, g1, g2, g3 = epsilon_greedy(values, eps_words, g0, g1, g2, g3)
    total, steps, terminated, q_next, updates = 0.0, 0, False, 0.0, agent.updates
    try:
        while steps < max_steps:
            next_feats, reward, terminated = send(action)
            steps += 1
            total += reward
            # Act on the next features, then learn (the Sarsa order).
            if terminated:
                next_action = None
            else:
                values = values_of(w_a, w_b, w_c, next_feats)
                next_action, g0, g1, g2, g3 = epsilon_greedy(values, eps_words, g0, g1, g2, g3)
                q_next = values[next_action]
            if learn:
                target = td_target(reward, gamma, q_next, terminated)
                now = value(weights[action], feats)
                step = (agent.alpha_for(0) if alpha is None else alpha) * (target - now)
                if not lam:
                    step_along(weights[action], feats, step)
                else:
                    traced_step(weights, agent.traces, feats, action, step, decay, accumulating)
                    if terminated:
                        agent.clear_traces()
                updates += 1
            if terminated:
                break
            action, feats = next_action, next_feats
    finally:
        agent.rng.setstate([g0, g1, g2, g3])
        agent.updates = updates
    return total, steps, terminated


def learner_sarsa(course, agent, learner, readings, max_steps, greedy_mode):
    """``LinearSarsa`` over ``course`` through a ``Learner`` (tiles, counted step
    sizes), from the task's readings ``readings``."""
    eps_words = 0 if greedy_mode else agent.epsilon * 4294967296.0
    learn, send = not greedy_mode, course.send
    feats = learner.features(readings[0], readings[1])
    g0, g1, g2, g3 = agent.rng.getstate()
    action, g0, g1, g2, g3 = epsilon_greedy(learner.values(feats), eps_words, g0, g1, g2, g3)
    total, steps, terminated = 0.0, 0, False
    try:
        while steps < max_steps:
            next_readings, reward, terminated = send(action)
            steps += 1
            total += reward
            next_feats = learner.features(next_readings[0], next_readings[1])
            if terminated:
                next_action = None
            else:
                next_action, g0, g1, g2, g3 = epsilon_greedy(learner.values(next_feats), eps_words, g0, g1, g2, g3)
            if learn:
                learner.update(feats, action, reward, next_feats, next_action, terminated)
                agent.updates += 1
            if terminated:
                break
            action, feats = next_action, next_feats
    finally:
        agent.rng.setstate([g0, g1, g2, g3])
        learner.sync()
    return total, steps, terminated


def q_learning(course, agent, state, max_steps, greedy_mode):
    """``QLearning`` with ``EpsilonGreedy`` over ``course``, from state ``state``."""
    values, n_actions, gamma = agent.table.values, agent.n_actions, agent.gamma
    alpha = None if agent.step_size.counts else agent.step_size(1)
    eps_words = 0 if greedy_mode else agent.epsilon * 4294967296.0
    learn, send = not greedy_mode, course.send
    start = state * n_actions
    g0, g1, g2, g3 = agent.rng.getstate()
    row = values[start:start + n_actions]
    action, g0, g1, g2, g3 = epsilon_greedy(row, eps_words, g0, g1, g2, g3)
    total, steps, terminated, updates = 0.0, 0, False, agent.updates
    try:
        while steps < max_steps:
            next_state, reward, terminated = send(action)
            steps += 1
            total += reward
            start = next_state * n_actions
            row = values[start:start + n_actions]
            if terminated:
                next_action = None
            else:
                next_action, g0, g1, g2, g3 = epsilon_greedy(row, eps_words, g0, g1, g2, g3)
            if learn:
                if alpha is None:
                    agent.update(state, action, reward, next_state, next_action, terminated)
                else:
                    k = state * n_actions + action
                    target = td_target(reward, gamma, max(row), terminated)
                    values[k] = moved(values[k], alpha, target)
                updates += 1
            if terminated:
                break
            state, action = next_state, next_action
    finally:
        agent.rng.setstate([g0, g1, g2, g3])
        agent.updates = updates
    return total, steps, terminated


def soq(course, agent, state, max_steps, greedy_mode):
    """``SOQ`` with ``UntriedFirst`` over ``course``, from state ``state``."""
    table, gamma = agent.table, agent.gamma
    actions, values, one_step = table.actions, table.values, agent.challenger == "one-step"
    alpha = None if agent.step_size.counts else agent.step_size(1)
    eps = 0 if greedy_mode else agent.epsilon
    eps_words = eps * 4294967296.0
    learn, send = not greedy_mode, course.send
    action = agent.policy.select_best(table, state, eps, agent.rng)
    g0, g1, g2, g3 = agent.rng.getstate()
    total, steps, terminated, updates = 0.0, 0, False, agent.updates
    try:
        while steps < max_steps:
            next_state, reward, terminated = send(action)
            steps += 1
            total += reward
            if terminated:
                next_action = None
            else:
                next_action = actions[next_state]
                explore = next_action == NO_ACTION
                if not explore and eps_words:
                    r, g0, g1, g2, g3 = word(g0, g1, g2, g3)
                    explore = r < eps_words
                if explore:
                    next_action, g0, g1, g2, g3 = _untried(table, next_state, g0, g1, g2, g3)
            if learn:
                if alpha is None:
                    agent.update(state, action, reward, next_state, next_action, terminated)
                else:
                    target = td_target(reward, gamma, values[next_state], terminated)
                    update_best(table, state, action, target, alpha, one_step)
                updates += 1
            if terminated:
                break
            state, action = next_state, next_action
    finally:
        agent.rng.setstate([g0, g1, g2, g3])
        agent.updates = updates
    return total, steps, terminated


def _untried(table, state, g0, g1, g2, g3):
    """``UntriedFirst.select_best``'s exploring step on whole words: (an action not yet
    tried in ``state``, else any; g0, g1, g2, g3)."""
    untried = table.untried(state)
    if untried:
        pick, g0, g1, g2, g3 = below(len(untried), g0, g1, g2, g3)
        action = untried[pick]
    else:
        action, g0, g1, g2, g3 = below(table.n_actions, g0, g1, g2, g3)
    return action, g0, g1, g2, g3


class Learner:
    """``LinearSarsa``'s values and update over NumPy copies of its weights and traces,
    for the cases ``linear_sarsa3`` does not play on plain lists (tile-coded features,
    counted step sizes, other feature or action counts).

    Bit for bit the agent's own: elementwise NumPy operations round as Python's do,
    and a value is summed in the agent's order over the nonzero features only, which
    equals the dense sum while every weight is finite and none is -0.0 (a weight
    trained from 0.0 or from ``init_scale`` never is: x + y is -0.0 only when both
    are). Should a weight stop being finite, the learner hands the episode's rest to
    the agent's own code (``sync`` first), so the episode stays exact.

    A feature is (left, right, active tiles or None).
    """

    def __init__(self, agent, coder):
        import numpy as np

        self.agent = agent
        self.coder = coder
        approx = agent.table
        self.n, self.m, self.n_actions = approx.n_features, approx.n_features + 1, approx.n_actions
        self.W = np.array(approx.weights, dtype=float)
        self.flat = memoryview(self.W.reshape(-1))
        self.Z = np.zeros_like(self.W) if agent.lam else None
        self.decay = agent.gamma * agent.lam
        self.accumulating = agent.trace == "accumulating"
        self.own = not (np.isfinite(self.W).all() and not np.signbit(self.W[self.W == 0]).any())

    def features(self, o0, o1):
        return (o0, o1, self.coder.active([o0, o1]) if self.coder is not None else None)

    def _dense(self, feat):
        return self.coder.features([feat[0], feat[1]]) if self.coder is not None else [feat[0], feat[1]]

    def values(self, feat):
        if self.own:
            return self.agent.table.values(self._dense(feat))
        return [self._value(feat, b) for b in range(self.n_actions)]

    def _value(self, feat, b):
        w, k = self.flat, b * self.m
        total = w[k + self.n]
        active = feat[2]
        if active is None:
            return total + w[k] * feat[0] + w[k + 1] * feat[1]
        for i in active:
            total += w[k + i]
        return total

    def update(self, feat, action, reward, next_feat, next_action, terminated):
        import numpy as np

        agent = self.agent
        if self.own:
            agent.update(self._dense(feat), action, reward, self._dense(next_feat), next_action, terminated)
            return
        target = reward
        if not terminated:
            target += agent.gamma * self._value(next_feat, next_action)
        step = agent.alpha_for(0) * (target - self._value(feat, action))
        W, Z, n, active = self.W, self.Z, self.n, feat[2]
        if Z is None:
            if active is None:
                W[action, :n] += step * np.array(feat[:2])
            else:
                W[action, active] += step
            W[action, n] += step
        else:
            Z *= self.decay
            if active is None:
                x = np.array(feat[:2])
                if self.accumulating:
                    Z[action, :n] += x
                else:
                    Z[action, :n][x != 0] = x[x != 0]
            elif self.accumulating:
                Z[action, active] += 1.0
            else:
                Z[action, active] = 1.0
            Z[action, n] = Z[action, n] + 1.0 if self.accumulating else 1.0
            W += step * Z
            if terminated:
                Z[:] = 0.0
        if not np.isfinite(W).all():
            self.sync()
            self.own = True

    def sync(self):
        """Leave the agent's weights (and traces) as its own updates would."""
        if self.own:
            return
        for row, values in zip(self.agent.table.weights, self.W.tolist()):
            row[:] = values
        if self.Z is not None:
            self.agent.traces = self.Z.tolist()


q_learning = inline.inlined(q_learning, epsilon_greedy=epsilon_greedy, below=below, word=word, td_target=td_target,
                            moved=moved)
soq = inline.inlined(soq, word=word, _untried=_untried, below=below, td_target=td_target, update_best=update_best,
                     moved=moved, mark_tried=mark_tried)
