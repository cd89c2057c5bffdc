"""The on-brick core: agents, tables, policies, features and the control loop.

Pure Python with no dependencies. It runs unchanged under CPython 3.5 (ev3dev-stretch)
and under MicroPython (Pybricks), so: no f-strings, annotations on variables,
dataclasses, enum, typing or numpy here. Random numbers always come from an injected
generator (``rng``), by default ``core.rng.Random``, which gives the same stream on
every interpreter.
"""

from .features import Calibration, Discretizer, StateIndex, TileCoder
from .linear import LinearApproximator
from .linear_sarsa import LinearSarsa
from .loop import run_episode
from .policies import EpsilonGreedy, Greedy, UntriedFirst
from .qlearning import QLearning
from .rng import Random
from .sarsa import Sarsa
from .sarsa_lambda import SarsaLambda
from .serialize import from_dict
from .soq import SOQ
from .step_sizes import Constant, Decaying, InverseVisits
from .tables import BestActionTable, QTable

__all__ = [
    "QLearning", "SOQ", "Sarsa", "SarsaLambda", "LinearSarsa",
    "QTable", "BestActionTable", "LinearApproximator",
    "EpsilonGreedy", "Greedy", "UntriedFirst",
    "Constant", "InverseVisits", "Decaying",
    "Discretizer", "StateIndex", "Calibration", "TileCoder",
    "Random", "run_episode", "from_dict",
]
