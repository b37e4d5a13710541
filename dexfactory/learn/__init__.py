"""Learning check: a type-conditioned grasp generator trained on the factory's grasps (flax, optax, orbax).

``train`` a run on a synthesis job, ``finetune`` it on another (a hybrid set), ``evaluate``
it on held-out objects: six-direction success, diversity and type accuracy per Feix type.
Imports are lazy so ``import dexfactory.learn`` does not load flax.
"""

from __future__ import annotations

_EXPORTS = {
    "GraspSet": "dexfactory.learn.dataset", "load_grasp_set": "dexfactory.learn.dataset",
    "grasp_set_from_table": "dexfactory.learn.dataset",
    "LearnConfig": "dexfactory.learn.config", "load_learn_config": "dexfactory.learn.config",
    "train": "dexfactory.learn.trainer", "read_run": "dexfactory.learn.trainer",
    "Generator": "dexfactory.learn.evaluation", "TemplateClassifier": "dexfactory.learn.evaluation",
    "evaluate": "dexfactory.learn.evaluation", "data_type_accuracy": "dexfactory.learn.evaluation",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(name)
