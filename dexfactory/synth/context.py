"""What a synthesis job loads once and every round uses: :class:`JobContext`."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

from dexfactory.errors import ConfigError
from dexfactory.randomize import RandomizationPreset, load_preset
from dexfactory.resources import resolve
from dexfactory.scene.hands import Hand, hand_identity, load_hand
from dexfactory.scene.objects import ObjectAsset, load_object_set
from dexfactory.sim import make_backend
from dexfactory.synth.config import SynthConfig
from dexfactory.synth.hostpool import HostPool, default_workers
from dexfactory.synth.templates import Template, hand_template_dir, load_templates, template_paths
from dexfactory.tactile.config import TactileConfig
from dexfactory.taxonomy import GraspType, parse_types


@dataclass
class JobContext:
    """The loaded hand, objects, types, engine and preset of a job, and the caches its chunks share.

    Attributes:
      config: the job config.
      hand: the hand.
      objects: the object set, in set order (``Plan.object_index`` indexes it).
      types: the requested grasp types.
      base_templates: the shipped (generation-0) templates of those types.
      backend: the sim engine (``dexfactory.sim.make_backend``) of stage 2 and validation.
      preset: the randomisation preset of validation (and the stage-1 scale range).
      tactile_config: the tactile grid, or None for a job without tactile.
      host_pool: threads for stage 2's per-candidate geometry.
      refine_scenes: fixed-object scenes per (object id, scale).
      validate_scenes: validation scenes (``validate.disturbance_test``'s ``scene_cache``).
      scene_sets: with ``batch_candidates``, the job's scene sets over every (object, grid
        scale), ``"free"`` (validation) and ``"fixed"`` (stage 2), built at first use.
      contact_cache: template contacts in body frames, per (template, scene) (``refine.candidate_inputs``).
      tactile_counts: part counts every tactile render pads to (None until the first render).
      inputs: where the hand, templates and object set are (:func:`job_inputs`).
    """

    config: SynthConfig
    hand: Hand
    objects: list[ObjectAsset]
    types: list[GraspType]
    base_templates: list[Template]
    backend: object  # a sim engine (cpu or mjx backend)
    preset: RandomizationPreset
    tactile_config: TactileConfig | None = None
    host_pool: HostPool | None = None
    refine_scenes: dict = field(default_factory=dict)
    validate_scenes: dict = field(default_factory=dict)
    scene_sets: dict = field(default_factory=dict)
    contact_cache: dict = field(default_factory=dict)
    tactile_counts: dict | None = None
    inputs: dict = field(default_factory=dict)


def job_inputs(config: SynthConfig, hand: Hand) -> dict:
    """Where a job's hand, templates and object set are, by absolute path and content hash, so
    its files can be read (``dexfactory validate JOB``) from any working directory.

    Args:
      config: the job config.
      hand: its loaded hand.

    Returns:
      ``{"hand": hand_identity, "templates": {"dir", "sha256"}, "objects": absolute path}``
      (kept in the manifest's ``state``).
    """
    tdir = hand_template_dir(hand, config.templates)
    digest = hashlib.sha256()
    for path in template_paths(hand.name, tdir):
        digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return {"hand": hand_identity(hand), "templates": {"dir": str(tdir), "sha256": digest.hexdigest()},
            "objects": str(resolve("scenes", config.objects, subdir="objects").resolve())}


def load_context(config: SynthConfig) -> JobContext:
    """Load hand, objects, templates (of the requested types), engine and preset.

    Args:
      config: the job config.

    Returns:
      The job's context (its host pool open; ``run_job`` closes it).

    Raises:
      ConfigError: the hand has no templates of the requested types.
    """
    hand = load_hand(config.hand)
    objects = load_object_set(config.objects)
    types = parse_types(config.types)
    templates = load_templates(hand, config.types, directory=config.templates, generations=0)
    if not templates:
        raise ConfigError(f"--types {config.types!r}: hand {hand.name!r} has no templates of these types in "
                          f"{hand_template_dir(hand, config.templates)}; make them (dexfactory templates make) or "
                          "choose other types")
    config = _with_hand_squeeze(config, hand)
    backend = make_backend(config.engine, impl=config.impl) if config.engine == "mjx" else make_backend("cpu")
    workers = config.host_workers if config.host_workers is not None else default_workers(config.engine)
    return JobContext(config=config, hand=hand, objects=objects, types=types, base_templates=templates,
                      backend=backend, preset=load_preset(config.randomization),
                      tactile_config=TactileConfig() if config.tactile else None, host_pool=HostPool(workers),
                      inputs=job_inputs(config, hand))


def _with_hand_squeeze(config: SynthConfig, hand: Hand) -> SynthConfig:
    """``config`` with stage 2's squeeze force from ``hand.yaml`` (``actuator.squeeze_force``)
    where the job config does not set ``refine.squeeze_normal_force`` itself.

    The job's hash is that of the config as given, like the hand's other ``hand.yaml`` values.

    Args:
      config: the job config.
      hand: the job's hand.

    Returns:
      The config stage 2 runs with (``config`` itself when nothing changes).
    """
    force = hand.config.actuator.squeeze_force
    if force is None or "squeeze_normal_force" in config.refine.model_fields_set:
        return config
    return config.model_copy(update={"refine": config.refine.model_copy(update={"squeeze_normal_force": force})})
