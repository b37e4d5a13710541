"""A small synthesis run for notebooks and tests: a few household objects, five Feix types, one
round, cpu engine. The `small` recipe (real_finetune/learn/small.yaml) trains on it and holds
baseball out for `evaluate`. It takes minutes on a CPU and gives the generator a few dozen grasps per type
(enough to show that type conditioning works, far too few for a useful generator)."""

from __future__ import annotations

from pathlib import Path

import yaml

from dexfactory.resources import tree

OBJECTS = ("tennis_ball", "juice_box", "baseball")
TYPES = "11,13,14"  # power sphere, precision sphere, tripod: the types these objects align in one short stage-1 pass


def small_synth_config(workdir: str | Path, *, objects=OBJECTS, types: str = TYPES, **overrides):
    """A :class:`~dexfactory.synth.config.SynthConfig` for a small run, its object set written
    into ``workdir`` (a subset of ``household``).

    Args:
      workdir: directory for the object-set YAML (created).
      objects: household object ids.
      types: Feix type selection.
      overrides: SynthConfig fields to change.
    """
    from dexfactory.synth.config import SynthConfig

    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    household = yaml.safe_load((tree("scenes") / "objects" / "household.yaml").read_text())
    household["objects"] = [o for o in household["objects"] if o["id"] in objects]
    household["name"] = "small"
    path = workdir / "small_objects.yaml"
    if not path.exists() or yaml.safe_load(path.read_text()) != household:
        tmp = path.with_suffix(".tmp")
        tmp.write_text(yaml.safe_dump(household))
        tmp.replace(path)
    cfg = {
        "objects": str(path.resolve()), "types": types, "n": 1_000_000, "replicas": 1, "max_rounds": 1,
        "candidates_per_round": 120, "align_seeds": 128, "max_chunk": 15, "tactile": True,
        "refine": {"scale_range": [1.0, 1.0]},
        # Stage 1 loose and short (stage 2 applies the strict filters): candidates from few seeds.
        "align": {"max_contact_error": 0.005, "max_normal_error": 0.6, "max_penetration": 0.01, "max_qp_residual": 0.5,
                  "steps": 40, "loss_collider_points": 96, "retry_seeds": 0, "near_miss_seeds": 0, "resample_seeds": 0,
                  "resample_pairs": 0, "keep_per_pair": 12},
    } | overrides
    return SynthConfig.model_validate(cfg)


# Trials per type of the small run's transfer (a few seconds each on a CPU): enough to put real-side
# rows of every type in the hybrid, far too few for a gap with a useful interval.
HYBRID_PER_TYPE = 4
# With that few trials the default gap policy (10) claims no gap; the small hybrid takes its real
# weights from gaps measured on 4 trials, to show the gap -> weight path (not to trust the gaps).
HYBRID_MIN_TRIALS = 4
# Not "hybrid": a directory named like a recipe in the working directory would shadow the recipe name.
HYBRID_DIR = "hybrid-set"


def small_hybrid(work: str | Path, job: str | Path | None = None, *, per_type: int = HYBRID_PER_TYPE,
                 reality: str = "default", seed: int = 0) -> dict:
    """The mixing layer on the small run: transfer trials on the sim stand-in, per-type gaps,
    and a hybrid build of the job's grasps + the trials' episodes (``work/transfer``, ``work/hybrid-set``).

    Resumable: trials already in ``work/transfer`` are not run again.

    Args:
      work: the small run's directory.
      job: the synthesis job [``work/job``].
      per_type: grasps replayed per type.
      reality: reality profile of the stand-in (``real_finetune/reality/``).
      seed: sampling seed of the transfer.

    Returns:
      ``{"transfer": dir, "hybrid": dir, "gaps": [GapRow], "manifest": hybrid.json}``.
    """
    from dexfactory.mix.config import GapPolicy, load_recipe
    from dexfactory.mix.gaps import ALL, compute_gaps
    from dexfactory.mix.hybrid import build_hybrid
    from dexfactory.mix.transfer import run_transfer

    work = Path(work)
    job = Path(job) if job is not None else work / "job"
    transfer = work / "transfer"
    trials = run_transfer(job, transfer, per_type=per_type, hardware="sim_allegro", reality=reality, seed=seed)
    policy = GapPolicy(min_trials=HYBRID_MIN_TRIALS, per_category_min_trials=HYBRID_MIN_TRIALS)
    rows = compute_gaps(trials, policy)
    gaps = {r.grasp_type: r.gap for r in rows if r.category == ALL and r.gap is not None}
    recipe = load_recipe(tree("real_finetune") / "recipes" / "hybrid.yaml")  # the shipped one, whatever the cwd holds
    manifest = build_hybrid([job], [transfer], recipe, work / HYBRID_DIR, gaps=gaps)
    return {"transfer": transfer, "hybrid": work / HYBRID_DIR, "gaps": rows, "manifest": manifest}
