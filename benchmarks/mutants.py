"""The mutation gate: plant named bugs one at a time and check that the tests catch each.

Run from the project root: ``python benchmarks/mutants.py`` (``make mutants``), or name
some: ``python benchmarks/mutants.py store-record-crc lap-batch``; ``--list`` prints the
table of mutants without running them. Each mutant is data: where (a key of ``FILES``, a
path that is easy to update when a module moves), the exact snippet it replaces (found
exactly once, or the gate refuses it; ``tests/test_mutants.py`` checks that every one still
applies) and its replacement, and the tests that should catch it (a small subset of
``make test``'s, node ids under ``tests/``).

A mutant is planted in a temporary copy of the source tree, never in the checkout: the
copy's ``src`` comes first on ``PYTHONPATH`` (checked before its tests run), so the tests,
and every ``brickrl`` process they start, import the mutated code. Killed is the named
tests failing (pytest's exit status 1); anything else (the tests passing, or not running
at all: a collection error, no tests found) is a survivor or an error, and the gate exits
1. Before the mutants, the named tests are run once on an unmutated copy, which must pass
(``--no-baseline`` skips it). A planted bug in a fast engine alone is caught only by the
differential tests that compare it with the layered loop, so each engine's copy of a
formula is its own mutant.
"""

import argparse
import ast
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

FILES = {
    "store": "src/brickrl/core/store.py",
    "store_format": "src/brickrl/core/store_format.py",
    "trainer": "src/brickrl/experiments/runs/trainer.py",
    "schedule": "src/brickrl/experiments/runs/schedule.py",
    "beacon_task": "src/brickrl/core/tasks/beacon.py",
    "world": "src/brickrl/sim/world.py",
    "kinematics": "src/brickrl/sim/kinematics.py",
    "sensors": "src/brickrl/sim/sensors.py",
    "line_sim": "src/brickrl/sim/line_follow.py",
    "agent": "src/brickrl/core/agent.py",
    "qlearning": "src/brickrl/core/qlearning.py",
    "soq": "src/brickrl/core/soq.py",
    "sarsa": "src/brickrl/core/sarsa.py",
    "linear_sarsa": "src/brickrl/core/linear_sarsa.py",
    "sarsa_lambda": "src/brickrl/core/sarsa_lambda.py",
    "fused": "src/brickrl/experiments/engines/fused.py",
    "fused_walker": "src/brickrl/experiments/engines/fused_walker.py",
    "fused_agents": "src/brickrl/experiments/engines/fused_agents.py",
    "words": "src/brickrl/experiments/engines/words.py",
    "inline_ast": "src/brickrl/experiments/engines/inline_ast.py",
    "walker_world": "src/brickrl/sim/walker_world.py",
    "walker_task": "src/brickrl/core/tasks/walker.py",
    "linear_kernels": "src/brickrl/experiments/engines/linear_kernels.py",
    "batch": "src/brickrl/experiments/engines/batch_line_follow.py",
    "batch_beacon": "src/brickrl/experiments/engines/batch_beacon.py",
    "batch_walker": "src/brickrl/experiments/engines/batch_walker.py",
}
"""Where each mutated module lives (the one table to update when modules move)."""


class Mutant:
    """One planted bug: ``target`` (exact text in ``FILES[file]``) becomes ``replacement``;
    ``tests`` are the node ids that must fail for it."""

    def __init__(self, name, file, target, replacement, tests, why):
        self.name = name
        self.file = file
        self.target = target
        self.replacement = replacement
        self.tests = tuple(tests)
        self.why = why

    @property
    def path(self):
        return FILES[self.file]

    def source(self, root=ROOT):
        with open(os.path.join(root, self.path), encoding="utf-8") as f:
            return f.read()

    def count(self, root=ROOT):
        """How many times the target occurs (1, or the mutant no longer applies)."""
        return self.source(root).count(self.target)

    def mutated(self, root=ROOT):
        """The mutated file's text; ValueError if the target is not found exactly once."""
        text = self.source(root)
        n = text.count(self.target)
        if n != 1:
            raise ValueError("mutant {}: its target is found {} times in {}, not once".format(
                self.name, n, self.path))
        return text.replace(self.target, self.replacement)

    def function(self, root=ROOT):
        """The ``file:function`` (``Class.method``) the target lies in."""
        text = self.source(root)
        line = text[:text.index(self.target)].count("\n") + 1
        best = None
        stack = [(ast.parse(text), "")]
        while stack:
            node, prefix = stack.pop()
            for child in ast.iter_child_nodes(node):
                if isinstance(child, (ast.FunctionDef, ast.ClassDef)):
                    name = prefix + child.name
                    if child.lineno <= line <= child.end_lineno and isinstance(child, ast.FunctionDef):
                        best = name
                    stack.append((child, name + "."))
        return "{}:{}".format(os.path.basename(self.path), best or "<module>")


def _t(module, *names):
    return ["tests/{}::{}".format(module, name) for name in names]


STORE = "core/test_store_damage.py"
BEACON_WORLD = "experiments/test_batch_beacon_world.py"
MUTANTS = [
    # -- the store: checksums, journal order, snapshot slots ---------------------------------
    Mutant("store-snapshot-crc", "store_format",
           "    if crc32(memoryview(data)[:len(data) - 4]) != crc:\n        raise Corrupt(\"checksum\")",
           "    if False:\n        raise Corrupt(\"checksum\")",
           _t(STORE, "test_every_corrupted_byte_recovers_a_committed_prefix"),
           "a damaged snapshot is loaded as if intact"),
    Mutant("store-record-crc", "store_format",
           "    if crc32(memoryview(data)[pos:crc_at], snapshot_crc) != struct.unpack_from(\"<I\", data, crc_at)[0]:\n"
           "        raise Corrupt(\"checksum\")",
           "    if False:\n        raise Corrupt(\"checksum\")",
           _t(STORE, "test_every_corrupted_byte_recovers_a_committed_prefix"),
           "a damaged journal record is replayed"),
    Mutant("store-record-bound", "store_format",
           "    out.extend(struct.pack(\"<I\", crc32(out, snapshot_crc)))\n    return bytes(out)",
           "    out.extend(struct.pack(\"<I\", crc32(out)))\n    return bytes(out)",
           _t(STORE, "test_a_lost_journal_or_newer_snapshot_falls_back_without_garbage"),
           "a journal record's checksum not bound to its snapshot (a record of a lost snapshot replays)"),
    Mutant("store-journal-order", "store", "if rec_seq != seq + 1:", "if rec_seq <= seq:",
           _t("core/test_store_journal_order.py", "test_a_missing_record_ends_the_replay_at_the_gap"),
           "a record out of sequence (a gap) is replayed"),
    Mutant("store-newest-snapshot", "store", "candidates.sort(key=lambda c: (c[0], c[1]))",
           "candidates.sort(key=lambda c: (-c[0], -c[1]))",
           _t(STORE, "test_a_lost_journal_or_newer_snapshot_falls_back_without_garbage"),
           "recovery loads the older of the two snapshots"),
    Mutant("store-slot", "store", "slot = 0 if self._base_slot is None else 1 - self._base_slot",
           "slot = 0",
           _t("core/test_store_crash.py", "test_a_power_cut_at_any_step_of_a_whole_rewrite"),
           "a snapshot overwrites the newest valid one (a power cut loses everything)"),
    # -- the reward pinning ------------------------------------------------------------------
    Mutant("reward-pin-sha", "trainer", "    if code.sha256 != sha:\n", "    if False:\n",
           _t("experiments/test_trust.py", "test_code_named_outside_the_run_or_changed_is_refused_unless_named_again"),
           "a pinned reward copy changed after training is run"),
    # -- the test schedule -------------------------------------------------------------------
    Mutant("test-schedule", "schedule", "return (episode + 1) % config.test_every == 0",
           "return episode % config.test_every == 0",
           _t("experiments/test_trainer.py", "test_record_last_keeps_only_the_final_greedy_test"),
           "tests follow the wrong training episodes"),
    Mutant("test-plan", "schedule", 'if m == "train" or _every_due(config, e)]', 'if m == "train"]',
           _t("experiments/test_batch_interface.py", "test_the_plan_is_the_trainer_s_schedule"),
           "the batched engines' plans hold no test episodes"),
    # -- arrival and crash -------------------------------------------------------------------
    Mutant("arrival-heading", "beacon_task", "seen <= distance and abs(off) <= heading",
           "seen <= distance and off <= heading",
           _t("sim/test_beacon.py", "test_arrival_is_what_the_ir_sensor_reads_as_on_the_robot"),
           "arrival with the beacon far to one side"),
    Mutant("crash-world", "world", "not self.mat.contains(self.x, self.y, self.robot.body_radius_mm)",
           "not self.mat.contains(self.x, self.y)",
           _t("sim/test_envs.py", "test_a_bad_pose_is_refused"),
           "a crash only once the robot's centre is past the wall"),
    Mutant("crash-fused", "fused", "on_mat = inside(x, y, body, high_x, body, high_y)",
           "on_mat = inside(x, y, 0.0, high_x, 0.0, high_y)",
           _t("experiments/test_fused.py", "test_fused_beacon_in_other_worlds"),
           "the fused beacon loop's crash test forgets the body's radius"),
    Mutant("crash-batch-beacon", "batch_beacon", "~((x >= b) & (x <= w_ - b) & (y >= b) & (y <= h_ - b))",
           "~((x >= 0) & (x <= w_ - b) & (y >= 0) & (y <= h_ - b))",
           _t(BEACON_WORLD, "test_driving_forward_into_each_wall_crashes_at_the_scalar_step"),
           "the batched beacon's crash test misses the left and bottom walls"),
    Mutant("off-mat-fused", "fused", "on_mat = inside(x, y, 0.0, width, 0.0, height)",
           "on_mat = inside(x, 1.0, 0.0, width, 0.0, height)",
           _t("experiments/test_fused_laps.py", "test_time_limits_and_falls_are_run_episode_bit_for_bit"),
           "the fused line follower goes on past the mat's bottom and top edges"),
    # -- sensor noise ------------------------------------------------------------------------
    Mutant("noise-light", "sensors", "    value += (u - 0.5) * noise\n", "    value += (u - 0.5) * noise * 0.5\n",
           _t("sim/test_world.py", "test_light_noise_spans_ten_percent_of_range"),
           "the light sensor's noise at half its span"),
    Mutant("noise-ir", "sensors", "round(d_cm * 100.0 / full_scale + (rand() - 0.5) * dn)",
           "round(d_cm * 100.0 / full_scale + (rand() - 0.5) * 0.5 * dn)",
           _t("sim/test_sensors.py", "test_noise_spans_plus_or_minus_its_units"),
           "the IR distance noise at half its span"),
    Mutant("noise-batch", "batch", "noise = (u - 0.5) * self.noise", "noise = (u - 0.5) * 0.0",
           _t("experiments/test_batch_kernels.py", "test_light_is_light_reading"),
           "the batched line follower reads without noise"),
    Mutant("noise-batch-ir", "batch_beacon", "np.where(near, 2 * (ir.distance_noise * 5), 2 * ir.distance_noise)",
           "np.where(near, 2 * (ir.distance_noise * 5), 0.0)",
           _t(BEACON_WORLD, "test_ir_readings_scatter_into_the_scalar_states"),
           "the batched beacon's IR distance reads without noise (beyond the near range)"),
    Mutant("noise-batch-walker", "batch_walker", "(self.draws.uniform(\"world\", who, (len(x),)) - 0.5) * light.noise",
           "(self.draws.uniform(\"world\", who, (len(x),)) - 0.5) * 0.0",
           _t("experiments/test_batch_walker.py", "test_batch_statistics_match_the_scalar_engine"),
           "the batched walker's light reads without noise"),
    # -- motion and skid ---------------------------------------------------------------------
    Mutant("skid", "kinematics", "        dth = (b - a) / axle_mm * turn_efficiency\n",
           "        dth = (b - a) / axle_mm\n",
           _t("sim/test_world.py", "test_tracks_skid_a_spin_down_to_their_turn_efficiency"),
           "tracks turn without skidding"),
    Mutant("arc", "kinematics", "chord = (a + b) / dth * sin(half)", "chord = (a + b) / 2.0",
           _t("sim/test_world.py", "test_an_arc_ends_on_its_circle"),
           "a turning robot moves the arc's length along its chord"),
    Mutant("skid-batch-beacon", "batch_beacon",
           "self.slip, self.axle, self.eff = robot.slip, robot.axle_mm, robot.turn_efficiency",
           "self.slip, self.axle, self.eff = robot.slip, robot.axle_mm, 1.0",
           _t(BEACON_WORLD, "test_the_tracks_turn_and_skid_as_the_scalar_worlds"),
           "the batched beacon's tracks turn without skidding"),
    Mutant("motion-batch", "batch", "        r.y += dx * s + dy * c\n", "        r.y += dx * s - dy * c\n",
           _t("experiments/test_batch_motion.py", "test_every_step_is_drive_from_the_pose_before"),
           "the batched line follower turns each move the wrong way"),
    # -- laps --------------------------------------------------------------------------------
    Mutant("lap", "line_sim", "lap = progress >= L", "lap = progress >= 0.9 * L",
           _t("sim/test_envs.py", "test_a_lap_returns_one_and_clears_the_threshold"),
           "a lap counted at 0.9 of the circuit"),
    Mutant("lap-batch", "batch", "return d <= width / 2, near, arc, px, py, progress, progress >= L",
           "return d <= width / 2, near, arc, px, py, progress, progress >= 0.9 * L",
           _t("experiments/test_batch_kernels.py", "test_truth_is_look"),
           "the batched line follower counts a lap at 0.9 of the circuit"),
    # -- the agents' updates -----------------------------------------------------------------
    Mutant("td-target", "agent", "return reward if terminated else reward + gamma * next_value",
           "return reward if terminated else reward + next_value",
           _t("core/test_golden.py", "test_tabular_agents_golden_values"),
           "the TD target does not discount"),
    Mutant("moved", "agent", "return value + alpha * (target - value)",
           "return value + alpha * alpha * (target - value)",
           _t("core/test_golden.py", "test_tabular_agents_golden_values"),
           "tabular updates take a step of alpha squared"),
    Mutant("update-q-learning", "qlearning", "best_next = 0.0 if terminated else self.table.best_value(next_state)",
           "best_next = 0.0 if terminated else self.table.get(next_state, 0)",
           _t("core/test_golden.py", "test_tabular_agents_golden_values"),
           "Q-learning bootstraps from action 0, not the best action"),
    Mutant("update-sarsa", "sarsa", "next_value = 0.0 if terminated else self.table.get(next_state, next_action)",
           "next_value = 0.0 if terminated else self.table.best_value(next_state)",
           _t("core/test_golden.py", "test_tabular_agents_golden_values"),
           "Sarsa bootstraps from the best action (Q-learning), not the next one"),
    Mutant("update-linear-sarsa", "linear_sarsa",
           "next_value = 0.0 if terminated else approx.value(next_features, next_action)",
           "next_value = 0.0 if terminated else approx.value(next_features, 0)",
           _t("core/test_golden.py", "test_linear_sarsa_golden_weights"),
           "linear Sarsa bootstraps from action 0, not the next one"),
    Mutant("update-sarsa-lambda", "sarsa_lambda", "        decay = self.gamma * self.lam\n",
           "        decay = self.lam\n",
           _t("core/test_sarsa_lambda.py", "test_the_reward_comes_back_discounted_by_gamma_lambda_per_step"),
           "Sarsa(lambda)'s traces decay by lambda alone, not gamma lambda"),
    Mutant("update-soq", "soq", "        values[state] = moved(values[state], alpha, target)\n",
           "        values[state] = target\n",
           _t("core/test_soq.py", "test_best_action_takes_a_q_learning_step"),
           "SOQ's stored best jumps to its target instead of taking a step"),
    Mutant("soq-challenger", "soq", "if best == NO_ACTION or estimate > values[state]:",
           "if best == NO_ACTION or estimate < values[state]:",
           _t("core/test_soq.py", "test_a_challenger_starts_from_initial_and_replaces_only_if_larger"),
           "a challenger replaces the best only when it is smaller"),
    Mutant("update-fused-soq", "fused_agents", "update_best(table, state, action, target, alpha, one_step)",
           "update_best(table, state, action, target, alpha, not one_step)",
           _t("experiments/test_fused.py", "test_fused_beacon_in_other_worlds"),
           "the fused beacon loop's SOQ challenger variants swapped"),
    Mutant("update-fused-q", "fused_agents", "td_target(reward, gamma, max(row), terminated)",
           "td_target(reward, gamma, min(row), terminated)",
           _t("experiments/test_fused.py", "test_fused_beacon_in_other_worlds"),
           "the fused beacon loop's Q-learning bootstraps from the worst action"),
    Mutant("update-fused-linear", "linear_kernels", 'return " + ".join(["{}[{}]".format(w, n)] + ',
           'return " + ".join(["0.0"] + ',
           _t("experiments/test_fused.py", "test_fused_episodes_are_run_episode_bit_for_bit"),
           "the fused line follower's linear Sarsa forgets the bias in its value"),
    Mutant("update-fused-tiles", "fused_agents", "target += agent.gamma * self._value(next_feat, next_action)",
           "target += self._value(next_feat, next_action)",
           _t("experiments/test_fused.py", "test_fused_episodes_are_run_episode_bit_for_bit"),
           "the fused line follower's tile-coded Sarsa does not discount"),
    Mutant("wrap-fused", "fused", "            x, y, th = along(x, y, th, dth, chord, half)\n            th = wrapped(th)\n",
           "            x, y, th = along(x, y, th, dth, chord, half)\n            th = th % 6.283185307179586\n",
           _t("experiments/test_fused.py", "test_fused_episodes_are_run_episode_bit_for_bit"),
           "the fused line follower wraps its heading into 0..2 pi, not -pi..pi"),
    Mutant("observe-walker", "walker_task", "obs = [left, right, (left - right) / 2.0]",
           "obs = [left, right, (right - left) / 2.0]",
           _t("core/test_walker_task.py", "test_counts_start_at_zero_and_count_active_steps_in_minus_half_to_half"),
           "the walker (layered and fused, one observation) sees the step counts' difference the wrong way round"),
    Mutant("step-fused-linear", "linear_kernels", '["    w[{}] += amount".format(n)]', '["    w[{}] += 0.0".format(n)]',
           _t("experiments/test_fused_linear_kernels.py", "test_values_value_and_step_are_the_approximator_s"),
           "the fused linear Sarsa's steps leave the bias"),
    Mutant("discount-fused-linear", "fused_agents", "td_target(reward, gamma, q_next, terminated)",
           "td_target(reward, 1.0, q_next, terminated)",
           _t("experiments/test_fused_walker.py", "test_fused_walker_episodes_are_run_episode_bit_for_bit"),
           "the fused linear Sarsa (line follower and walker) does not discount"),
    Mutant("traces-bias", "linear_sarsa", "z[n] = z[n] + 1.0 if accumulating else 1.0",
           "z[n] = 1.0",
           _t("experiments/test_fused_linear_kernels.py", "test_traced_step_decays_then_marks_the_taken_action"),
           "linear Sarsa's accumulating traces replace the bias trace instead of adding to it"),
    Mutant("inline-copy-in", "inline_ast", " or seen[t.id] != (copy_in is not None):", ":",
           _t("experiments/test_inline.py", "test_the_inlined_loop_gives_the_loop_s_floats"),
           "the inliner computes a kernel's result into a caller's name the kernel still reads"),
    Mutant("epsilon-words", "words", "        if r < eps_words:", "        if r > eps_words:",
           _t("experiments/test_fused.py", "test_the_generator_on_whole_words_is_random_s_stream"),
           "the fused loops explore when the policy would not"),
    Mutant("phase-lock", "walker_world", "if -lock < gap < lock:", "if -lock < gap < 0.0:",
           _t("sim/test_walker.py", "test_nearly_in_phase_sides_lock_together"),
           "the walker's sides lock together only when the left crank lags"),
    Mutant("slip-back", "walker_world", "            m0 = back if back > -slip else -slip\n",
           "            m0 = back\n",
           _t("sim/test_walker.py", "test_an_unpowered_crank_slips_back_to_rest_and_braking_slows_it"),
           "an unpowered left crank falls back to rest at once"),
    Mutant("update-batch-linear", "batch", "target = reward + np.where(terminated, 0.0, self.gamma * q_next)",
           "target = reward + np.where(terminated, 0.0, q_next)",
           _t("experiments/test_batch.py", "test_batch_learners_follow_the_scalar_agents_rules"),
           "the batched line follower's linear Sarsa does not discount"),
    Mutant("update-batch-soq", "batch_beacon", "replace = ~same & ((best == NO_ACTION) | (estimate > v))",
           "replace = ~same & (best == NO_ACTION)",
           _t("experiments/test_batch.py", "test_batch_tables_follow_the_scalar_agents_rules"),
           "the batched SOQ's challenger never displaces the stored best"),
    Mutant("update-batch-q", "batch_beacon", "target = r + np.where(terminated, 0.0, gamma * Q[at2].max(axis=1))",
           "target = r + np.where(terminated, 0.0, gamma * Q[at2].mean(axis=1))",
           _t("experiments/test_batch.py", "test_batch_tables_follow_the_scalar_agents_rules"),
           "the batched Q-learning bootstraps from the mean action"),
    Mutant("update-batch-walker", "batch_walker", "        Z[who] *= self.gamma * self.lam\n",
           "        Z[who] *= self.lam\n",
           _t("experiments/test_batch_walker.py", "test_batch_learners_follow_the_scalar_agents_rules"),
           "the batched walker's traces decay by lambda alone"),
]


# -- running ---------------------------------------------------------------------------------

_IGNORE = shutil.ignore_patterns(".git", ".venv", "out", "__pycache__", ".pytest_cache", ".hypothesis",
                                 "*.egg-info", "site")


def _copy_tree(into):
    tree = os.path.join(into, "tree")
    shutil.copytree(ROOT, tree, ignore=_IGNORE, symlinks=True)
    return tree


def _env(tree):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([os.path.join(tree, "src")] + (
        [env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    env.pop("BRICKRL_CACHE_DIR", None)  # a fresh cache: nothing computed by unmutated code is reused
    for name in [k for k in env if k.startswith("PYTEST_")]:  # not a worker of the suite that runs the gate
        env.pop(name)
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def _check_imports_copy(tree, env):
    out = subprocess.run([sys.executable, "-c", "import brickrl; print(brickrl.__file__)"],
                         cwd=tree, env=env, capture_output=True, text=True)
    where = os.path.realpath(out.stdout.strip())
    if not where.startswith(os.path.realpath(tree) + os.sep):
        raise RuntimeError("the copy's tests would import brickrl from {}, not from the copy".format(
            where or out.stderr.strip()))


def _pytest(tree, tests, timeout):
    env = _env(tree)
    _check_imports_copy(tree, env)
    cmd = [sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", "-p", "no:randomly"]
    try:
        out = subprocess.run(cmd + list(tests), cwd=tree, env=env, capture_output=True, text=True,
                             timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, "timed out after {} s".format(timeout)
    lines = out.stdout.strip().splitlines() or [""]
    failed = [line.split(" - ")[0] for line in lines if line.startswith(("FAILED ", "ERROR "))]
    return out.returncode, "; ".join(failed[:1] + lines[-1:])


def run_one(mutant, timeout):
    """(verdict, seconds, detail): ``killed``, ``survived`` or ``error``."""
    start = time.time()
    scratch = tempfile.mkdtemp(prefix="brickrl-mutant-")
    try:
        tree = _copy_tree(scratch)
        text = mutant.mutated(tree)
        with open(os.path.join(tree, mutant.path), "w", encoding="utf-8") as f:
            f.write(text)
        rc, tail = _pytest(tree, mutant.tests, timeout)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    verdict = {1: "killed", 0: "survived"}.get(rc, "error")
    return verdict, time.time() - start, tail


def baseline(mutants, timeout):
    """(passed, detail) of every named test on an unmutated copy."""
    tests = sorted(set(t for m in mutants for t in m.tests))
    scratch = tempfile.mkdtemp(prefix="brickrl-mutant-")
    try:
        rc, tail = _pytest(_copy_tree(scratch), tests, timeout)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return rc == 0, tail


def _short(tests):
    return ", ".join(t.split("::")[-1] for t in tests)


def _row(cells, widths):
    return "| " + " | ".join(str(c).ljust(w) for c, w in zip(cells, widths)) + " |"


def print_table(rows):
    head = ("mutant", "file:function", "tests run", "verdict", "seconds")
    widths = [max(len(str(r[i])) for r in rows + [head]) for i in range(len(head))]
    print(_row(head, widths))
    print("| " + " | ".join("-" * w for w in widths) + " |")
    for r in rows:
        print(_row(r, widths))
    sys.stdout.flush()


def _stop(signum, frame):
    raise KeyboardInterrupt  # so that the temporary copy is removed on the way out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("names", nargs="*", help="mutants to run (default: all)")
    parser.add_argument("--list", action="store_true", help="print the mutants, run nothing")
    parser.add_argument("--no-baseline", action="store_true", help="skip the unmutated run of the tests")
    parser.add_argument("--tests", nargs="+", metavar="TEST",
                        help="run these tests (paths or node ids) instead of each mutant's own, "
                             "to find which tests catch it")
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds per pytest run (default 600)")
    args = parser.parse_args(argv)
    known = dict((m.name, m) for m in MUTANTS)
    unknown = [n for n in args.names if n not in known]
    if unknown:
        parser.exit(2, "mutants.py: no mutant named {} (see --list)\n".format(", ".join(unknown)))
    chosen = [known[n] for n in args.names] if args.names else MUTANTS
    if args.tests:
        chosen = [Mutant(m.name, m.file, m.target, m.replacement, args.tests, m.why) for m in chosen]
    if args.list:
        for m in chosen:
            print("{}  {}  [{}]  {}".format(m.name, m.function(), _short(m.tests), m.why))
        return 0
    signal.signal(signal.SIGTERM, _stop)
    for m in chosen:
        m.mutated()  # every target applies before anything runs
    if not args.no_baseline:
        ok, tail = baseline(chosen, args.timeout)
        print("baseline (unmutated): {}".format(tail))
        if not ok:
            print("the named tests fail without any mutant: fix them first", file=sys.stderr)
            return 1
    rows = []
    for m in chosen:
        verdict, seconds, tail = run_one(m, args.timeout)
        rows.append((m.name, m.function(), _short(m.tests), verdict, "{:.1f}".format(seconds)))
        print("{}: {} in {:.1f} s ({})".format(m.name, verdict, seconds, tail), file=sys.stderr)
    print_table(rows)
    alive = [r[0] for r in rows if r[3] != "killed"]
    print("{} of {} mutants killed{}".format(len(rows) - len(alive), len(rows),
                                             "; not killed: " + ", ".join(alive) if alive else ""))
    return 1 if alive else 0


if __name__ == "__main__":
    sys.exit(main())
