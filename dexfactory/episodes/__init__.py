"""Sim demonstration episodes: validated grasps rolled out as full tabletop picks, written in the
episode HDF5 layout real collection uses (``dexfactory.data.episodes``).

A stage above ``validate/`` (it reuses the lift test's tabletop scene), ``tactile/`` and
``data/``: ``data/`` may not import simulation code, so the roller lives here.
"""

from dexfactory.episodes.config import EpisodeConfig
from dexfactory.episodes.job import plan_episodes, run_episodes
from dexfactory.episodes.rollout import roll_episode

__all__ = ["EpisodeConfig", "plan_episodes", "roll_episode", "run_episodes"]
