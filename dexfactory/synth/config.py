"""Configuration of the synthesis job (``dexfactory synth``): pydantic models, YAML-loadable.

Every field has a default sized for the README's quick start (a 2-core CPU, < 10 minutes,
>= 1,000 validated grasps over >= 10 types). CLI flags override fields; the job's output
directory is not part of the config (a job is identified by its config hash, wherever it runs).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Literal

import pydantic

from dexfactory.errors import ConfigError
from dexfactory.protocol import ValidationProtocol
from dexfactory.synth.align import AlignConfig
from dexfactory.yamlconfig import format_validation_error, load_model


class _Strict(pydantic.BaseModel):
    model_config = pydantic.ConfigDict(extra="forbid")


class RefineConfig(_Strict):
    """Stage 2: springs pull template contacts onto the object (Dexonomy gains), then filters."""

    iterations: int = pydantic.Field(20, ge=1, description="spring updates (xfrc recomputed from body poses)")
    substeps: int = pydantic.Field(10, ge=1, description="physics steps per spring update")
    normal_gain: float = pydantic.Field(500.0, gt=0, description="N/m along the object normal")
    tangent_gain: float = pydantic.Field(100.0, gt=0, description="N/m in the tangent plane")
    max_spring_force: float = pydantic.Field(5.0, gt=0, description="N, clip per contact spring")
    move_root: bool = pydantic.Field(True, description="let the hand root back out of penetrations (loose weld)")
    max_root_step: float = pydantic.Field(0.004, gt=0, description="m the root may move per spring update")
    root_slack: float = pydantic.Field(0.0005, ge=0, description="m of penetration the root ignores")
    finger_root_share: float = pydantic.Field(0.0, ge=0, le=1, description="share of a finger penetration the root takes")
    root_samples: int = pydantic.Field(
        2048, ge=16, description="object surface points the root's backing-out measures penetrations with (the "
        "deepest one inside each pushing collider; 2,048 read a ball's palm penetration at most 0.06 mm short)")
    contact_distance: float = pydantic.Field(0.002, gt=0, description="m: a required group must come this close")
    max_penetration: float = pydantic.Field(0.001, ge=0, description="m of hand-object penetration tolerated")
    max_qp_residual: float = pydantic.Field(1e-3, gt=0, description="contact-force QP residual threshold")
    # The QP's 400 FISTA iterations do not always converge, so some rejects are the solver's; off
    # by default: the six-direction test rejects nearly all of them anyway (docs, tuning notes).
    qp_retry_iters: int = pydantic.Field(
        0, ge=0, description="QP iterations for a second solve of candidates over max_qp_residual after the first "
        "400 (0 = no second solve)")
    squeeze_normal_force: float = pydantic.Field(2.0, gt=0, description="N: the strongest QP contact force at squeeze")
    pregrasp_clearance: float = pydantic.Field(0.04, gt=0, description="m: fingers opened until this clear")
    pregrasp_iterations: int = pydantic.Field(10, ge=1, description="opening steps (J^T n) at most")
    approach_checks: int = pydantic.Field(
        10, ge=0, description="points on the straight pregrasp -> grasp joint path at which no finger link may "
        "cut into the object (approach_cut_depth deeper than at the grasp); a finger that does opens less (0 = no check)")
    # A thumb thrown between joint limits can sweep through the object and knock it before any
    # push; grazes matter too, on small objects (docs/architecture.md, tuning notes).
    approach_cut_depth: float = pydantic.Field(0.001, ge=0, description="m: deepest allowed cut on the approach path")
    # A finger cut back to (near) the grasp may start inside the object (stage 2 tolerates 1 mm)
    # and push it alone before the other fingers close (docs, tuning notes).
    approach_backoff: float = pydantic.Field(
        0.006, ge=0, description="m: a cut-back finger that would start inside the object starts this clear of it "
        "instead, backed off from the grasp along J^T n (0 = off)")
    scale_step: float = pydantic.Field(0.05, gt=0, description="stage-1 scales snap to this grid (one scene per scale)")
    scale_range: tuple[float, float] | None = pydantic.Field(
        None, description="stage-1 scale search range; None = the randomisation preset's object_scale (or 1)")


class GrowthConfig(_Strict):
    """Template growth: validated grasps of a round become templates of the next."""

    enabled: bool = True
    max_generation: int = pydantic.Field(2, ge=0, description="grown templates stop at this generation")
    per_type: int = pydantic.Field(4, ge=0, description="new templates per grasp type and round")


# Quick-start stage 1: a coarse first pass over every (template, object), retried on the most
# promising pairs of templates that found nothing, then most seeds spent around the poses that
# aligned (resampling, each template's best few pairs), a light penetration term in the loss
# (every collider point is still checked at the end), and more survivors per pair. Contacts
# must meet the surface within the protocol's 1 mm; the normal, penetration and QP filters are
# loose, since a rigid template matches a household object only approximately (wraps, pinches
# on flat faces) and stage 2 applies the strict ones (1 mm penetration, QP residual 1e-3).
# (How the contact threshold and keep_per_pair were chosen: docs/architecture.md, tuning notes.)
QUICKSTART_ALIGN = dict(loss_collider_points=16, steps=30, retry_seeds=24, near_miss_seeds=48, resample_seeds=160,
                        resample_pairs=3,
                        keep_per_pair=168, max_contact_error=1e-3, max_normal_error=0.5, max_penetration=5e-3,
                        max_qp_residual=0.75)

# Sizing of ``--engine mjx`` (a GPU): MJX wants thousands of worlds per call and each call costs
# a host round trip, so a chunk is a whole (object, scale) group of mixed types, and stage 1
# resamples every pair that aligned and keeps far more poses per pair. Applied to the fields a
# config or flag does not set.
# Its chunks mix types, so a type quota could not hold a type back without its chunk's others:
# an mjx job runs without one (every round aligns every template, as before quotas).
MJX_SIZING = dict(max_chunk=4096, chunk_by_type=False, probe_per_type=1024, prune_after=512, batch_candidates=16384,
                  type_quota=False)
MJX_ALIGN_SIZING = dict(resample_seeds=2048, resample_pairs=0, keep_per_pair=1024, batch_size=16384,
                        pad_batches=True)


def mjx_align_sizing(n: int) -> dict:
    """``MJX_ALIGN_SIZING`` for a job of ``n`` grasps: the resampling seeds and poses kept per
    (template, object) grow with ``n`` (the power of two nearest n / 12, 2,048 to 8,192), so a
    100K job gets ~4x the candidates a round (and fuller chunks) instead of needing more rounds
    than ``max_rounds``; jobs up to ~35K keep 2,048 seeds / 1,024 poses.

    Args:
      n: the job's target grasp count.

    Returns:
      ``AlignConfig`` fields for an mjx job.
    """
    seeds = int(min(8192, max(2048, 2 ** round(math.log2(max(n, 1) / 12)))))
    return {**MJX_ALIGN_SIZING, "resample_seeds": seeds, "keep_per_pair": seeds // 2}
# The scale grid (one scene per scale) is the CPU's 0.05 on a GPU too: a coarser grid moves a
# wrap's contacts when its scale snaps (docs/architecture.md, tuning notes).


class SynthConfig(_Strict):
    """The whole job: what to synthesise, on which engine, and how much."""

    hand: str = "allegro"
    templates: str | None = pydantic.Field(
        None, description="the hand's template directory; None = its own (templates/ beside its hand.yaml, "
        "scenes/templates/<hand>/ for a shipped hand)")
    objects: str = "household"
    types: str = "all"
    n: int = pydantic.Field(1000, ge=1, description="stop once this many grasps passed validation")
    engine: Literal["cpu", "mjx"] = "cpu"
    impl: Literal["jax", "warp"] | None = None
    randomization: str = "default"
    replicas: int = pydantic.Field(2, ge=1, description="K randomised replicas per grasp (soft success)")
    seed: int = 0
    max_rounds: int = pydantic.Field(6, ge=1)
    candidates_per_round: int | None = pydantic.Field(None, ge=1, description="aligned candidates sent to stage 2 per round; None = 3 n (the job stops at n, so the last ones may never run)")
    probe_per_type: int = pydantic.Field(64, ge=1, description="candidates per type tried first in a round; the rest go in order of the types' success rate")
    align_seeds: int = pydantic.Field(8, ge=1, description="stage-1 first-pass seeds per (template, object)")
    prune_after: int = pydantic.Field(
        0, ge=0, description="drop a (type, object) pair's later candidates in a round once this many of them validated "
                             "none (0 = never; mjx default 512: its chunks mix types, so chunk order cannot skip a dead pair)")
    max_chunk: int = pydantic.Field(64, ge=1, description="most candidates in one shard (small: the per-type probes take whole chunks)")
    chunk_by_type: bool = pydantic.Field(True, description="a chunk holds one grasp type (False: a whole (object, scale) group)")
    batch_candidates: int = pydantic.Field(
        0, ge=0, description="run consecutive chunks' stage 2 and validation as one engine batch per scene set (objects of "
                             "one part layout in one model) once this many candidates have gathered; 0 = each chunk on "
                             "its own (the cpu default; mjx default 16384)")
    host_workers: int | None = pydantic.Field(
        None, ge=0, description="processes for stage 2's per-candidate geometry; None = every core on mjx, 0 on cpu")
    type_quota: bool = pydantic.Field(
        True, description="give each grasp type an even share of n (n / the types round 0 aligns): a round runs a type's "
        "chunks only while it is under its share, the next round aligns only the templates grown for the types still "
        "under theirs (a growth round), and once no growth round is left the rounds' unrun candidates fill n, the "
        "best estimated success rate first. False: every round aligns every template and runs until n (the mjx default)")
    quota_candidates: float = pydantic.Field(
        2.0, gt=0, description="with type_quota, a type under its share runs at most this many times its share in "
        "candidates a round (one that validates fewer than 1 in this many waits for its grown templates)")
    quota_growth_templates: int = pydantic.Field(
        8, ge=0, description="with type_quota, the job's growth rounds align at most this many grown templates in all: "
        "every one of the type with the fewest grasps first, then the next (stage 1 costs about as much per template as "
        "in round 0, so this bounds what growth adds to the job)")
    spread_categories: bool = pydantic.Field(
        True, description="spread each grasp type over its object categories: the round's candidate cut and its "
        "chunk order take a type's candidates round-robin over categories (then objects), its probe takes a chunk of "
        "every category it has candidates on, and with type_quota a "
        "category holding its even part of the type's share (share / the type's categories in the plan) waits "
        "until the type's other chunks have run. False: a type's candidates drawn at random, its chunks in object "
        "order, and whichever category validates best may take its whole share")
    tactile: bool = True
    align: AlignConfig = AlignConfig(**QUICKSTART_ALIGN)
    refine: RefineConfig = RefineConfig()
    growth: GrowthConfig = GrowthConfig()
    protocol: ValidationProtocol = pydantic.Field(
        ValidationProtocol(), description="validation protocol: the physics of every stage's worlds and QPs, "
        "and the disturbance test (part of the job's hash)")

    @pydantic.model_validator(mode="before")
    @classmethod
    def _sizing(cls, data):
        """A nested section changes only the fields it names: ``align`` over the quick start's
        stage-1 settings, and on ``engine: mjx`` everything over the GPU sizing."""
        if not isinstance(data, dict):
            return data
        def set_fields(value) -> dict:  # what a config or flag set in a nested section
            value = value.model_dump(exclude_unset=True) if isinstance(value, pydantic.BaseModel) else value
            return value or {}

        for section, key in (("align", "qp_friction"), ("align", "qp_torsional"), ("refine", "friction")):
            if isinstance(data.get(section), dict) and key in data[section]:
                raise ValueError(f"'{section}.{key}' moved to 'protocol.physics.friction' (sliding, torsional, "
                                 "rolling): one friction for every stage")
        mjx = data.get("engine") == "mjx"
        if mjx:
            data = {**MJX_SIZING, **data}
        try:
            n = int(data.get("n", cls.model_fields["n"].default))
        except (TypeError, ValueError, OverflowError):  # field validation reports a bad n
            n = cls.model_fields["n"].default
        gpu = mjx_align_sizing(n) if mjx else {}
        if data.get("align") is None or isinstance(data["align"], (dict, pydantic.BaseModel)):
            data["align"] = {**QUICKSTART_ALIGN, **gpu, **set_fields(data.get("align"))}
        return data  # anything else under align: field validation names it

    @pydantic.model_validator(mode="after")
    def _round_budget(self):
        if self.candidates_per_round is None:
            self.candidates_per_round = 3 * self.n
        return self

    def hashed(self) -> dict:
        """The fields that define the job's output: all but ``host_workers`` (how many processes
        measure stage 2 changes no result), a zero ``batch_candidates`` and an unset ``templates``,
        and not the output dir.

        Returns:
          The JSON-able config whose hash (``data.shards.config_hash``) names the job.
        """
        # batch_candidates 0, templates None and type_quota off are how every job ran before
        # those fields existed: their hashes stay.
        # Likewise spread_categories and align.resample_by_category off.
        exclude = ({"host_workers"} | ({"batch_candidates"} if self.batch_candidates == 0 else set())
                   | ({"templates"} if self.templates is None else set())
                   | ({"type_quota", "quota_candidates", "quota_growth_templates"} if not self.type_quota else set())
                   | ({"spread_categories"} if not self.spread_categories else set()))
        exclude = {k: True for k in exclude}
        if not self.align.resample_by_category:
            exclude["align"] = {"resample_by_category"}
        return self.model_dump(mode="json", exclude=exclude)


def load_config(path: str | Path | None = None, **overrides) -> SynthConfig:
    """Defaults, or ``path`` (YAML), with ``overrides`` (CLI flags; None = not given) applied.

    Args:
      path: a job config YAML, or None for the defaults.
      **overrides: field values; None means not given.

    Returns:
      The :class:`SynthConfig`.

    Raises:
      ConfigError: the YAML or a field is invalid (the message names file and field).
    """
    given = {k: v for k, v in overrides.items() if v is not None}
    if path is None:
        try:
            return SynthConfig.model_validate(given)
        except pydantic.ValidationError as exc:
            raise ConfigError(format_validation_error("synth options (command-line flags)", exc)) from exc
    return load_model(path, SynthConfig, **given)
