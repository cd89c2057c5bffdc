"""When a run tests: the schedule of greedy test episodes (``RunConfig.test_after``).

The trainer asks ``test_due`` after each training episode, and a run directory's reader
asks it of the log it reads (a test row must follow where one was due), so that the
two never disagree. Under ``test_after="improvement"`` the answer comes from the
training rows so far, through the task's ``TaskSpec.improved``: a resumed run, whose
rows are its log's, tests exactly where the unbroken run did.
"""

from .tasks import task_spec


def test_due(config, rows):
    """Whether a greedy test follows the last of ``rows`` (a run's rows so far, in order)."""
    if not rows or rows[-1].mode != "train":
        return False
    if config.test_after == "every":
        return (rows[-1].episode + 1) % config.test_every == 0
    return bool(task_spec(config.task).improved([r for r in rows if r.mode == "train"]))
