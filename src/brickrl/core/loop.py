"""The control loop: one episode of an agent on a task.

A task is anything with ``reset(rng) -> obs`` and ``step(action) -> (obs, reward,
terminated)``; the toy tasks here, the simulator and a real robot all are. The
loop is the Sarsa order of ``core.agent``: the next action is chosen before the
update that needs it, and nothing is carried between calls in hidden state.
"""

from . import checks


def run_episode(task, agent, rng, max_steps, greedy=False):
    """Run one episode; a training episode learns, a greedy (test) one does not.

    Args:
        task: the environment.
        agent: any core agent.
        rng: the generator the task draws its start from.
        max_steps: the episode is truncated after this many steps.
        greedy: a test episode (no exploration, no updates).

    Returns:
        dict with ``return`` (sum of rewards), ``steps`` and ``terminated``
        (False when truncated by ``max_steps``).
    """
    max_steps = checks.count("max_steps", max_steps)
    agent.greedy = greedy
    agent.reset_episode()
    obs = task.reset(rng)
    action = agent.act(obs)
    total = 0.0
    steps = 0
    terminated = False
    while steps < max_steps:
        next_obs, reward, terminated = task.step(action)
        steps += 1
        total += reward
        next_action = None if terminated else agent.act(next_obs)
        agent.learn(obs, action, reward, next_obs, next_action, terminated)
        if terminated:
            break
        obs, action = next_obs, next_action
    agent.greedy = False
    return {"return": total, "steps": steps, "terminated": terminated}
