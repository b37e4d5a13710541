"""Learning-check benchmark: does type conditioning work, and how do generated grasps validate?

    python benchmarks/learn.py --work runs/learn-bench [--data RUN] [--recipe small] [--per-type 16]

Trains the generator twice on the same grasps (type-conditioned and type-blind, one recipe),
generates ``--per-type`` grasps of each type on the training objects and reports type accuracy
(nearest shipped template) for both, next to the training data's own; then validates
``--val-per-type`` conditioned grasps per type on the held-out objects with the six-direction
test (cpu engine). Without ``--data`` it makes the small synthesis run of the notebooks
(``dexfactory.learn.small``) in ``--work``. Writes benchmarks/results/learn-<device>.json.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import jax
from device_info import cpu_model, write_result

from dexfactory.learn.config import load_learn_config
from dexfactory.learn.dataset import load_grasp_set
from dexfactory.learn.evaluation import data_type_accuracy, evaluate
from dexfactory.learn.trainer import train
from dexfactory.scene.hands import load_hand


def device_name() -> str:
    d = jax.devices()[0]
    if d.platform != "cpu":
        return f"{d.platform}-{d.device_kind}".replace(" ", "_").lower()
    return f"cpu-{os.cpu_count()}core"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, required=True, help="directory for the runs")
    ap.add_argument("--data", type=Path, help="synthesis job to train on [the small run, made in --work]")
    ap.add_argument("--recipe", default="small")
    ap.add_argument("--per-type", type=int, default=16)
    ap.add_argument("--val-per-type", type=int, default=8)
    ap.add_argument("--out", type=Path, help="result JSON [benchmarks/results/learn-<device>.json]")
    ap.add_argument("--notes", default="", help="free text stored with the result (e.g. how loaded the machine was)")
    args = ap.parse_args()

    t0 = time.perf_counter()
    data = args.data
    if data is None:
        from dexfactory.learn.small import small_synth_config
        from dexfactory.synth.pipeline import run_job

        data = args.work / "job"
        run_job(small_synth_config(args.work), data)
    synth_s = time.perf_counter() - t0
    recipe = load_learn_config(args.recipe)
    blind_recipe = recipe.model_copy(update={"model": recipe.model.model_copy(update={"type_conditioning": False})})
    gs = load_grasp_set(data, objects=recipe.train.objects, success_only=recipe.train.success_only)
    t1 = time.perf_counter()
    cond = train(data, recipe, args.work / "generator", display="plain")
    t2 = time.perf_counter()
    blind = train(data, blind_recipe, args.work / "generator-blind", display="plain")
    acc_c = evaluate(cond.run_dir, "train", per_type=args.per_type, validate=False)
    acc_b = evaluate(blind.run_dir, "train", per_type=args.per_type, validate=False)
    t3 = time.perf_counter()
    val = evaluate(cond.run_dir, "heldout", per_type=args.val_per_type, validate=True) if cond.metrics["eval_on"] == "holdout_objects" else None
    t4 = time.perf_counter()
    result = {
        "benchmark": "learn", "notes": args.notes, "device": device_name(), "cpu": cpu_model(), "jax_backend": jax.default_backend(),
        "data": str(data), "rows": len(gs), "types": gs.types, "objects": list(gs.object_ids), "recipe": recipe.model_dump(),
        "type_accuracy": {"conditioned": acc_c.overall["type_accuracy"], "type_blind": acc_b.overall["type_accuracy"],
                          "training_data": data_type_accuracy(gs, load_hand(gs.hand)),
                          "per_type": {str(t): {"conditioned": acc_c.per_type[t]["type_accuracy"],
                                                "type_blind": acc_b.per_type[t]["type_accuracy"]} for t in acc_c.per_type},
                          "generated_per_type_and_object": args.per_type, "objects": acc_c.objects},
        "heldout_validation": None if val is None else {"objects": val.objects, "per_type_and_object": args.val_per_type,
                                                        "overall_success": val.overall["success"],
                                                        "per_type": {str(t): {k: r[k] for k in ("name", "generated", "success", "type_accuracy", "diversity")}
                                                                     for t, r in val.per_type.items()}},
        "train_summary": {"conditioned": cond.metrics, "type_blind": blind.metrics},
        "seconds": {"synth_or_load": round(synth_s, 1), "train_conditioned": round(t2 - t1, 1), "train_blind_and_type_eval": round(t3 - t2, 1),
                    "heldout_validation": round(t4 - t3, 1)},
    }
    out = args.out or Path(__file__).resolve().parent / "results" / f"learn-{device_name()}.json"
    write_result(result, out)
    print(json.dumps(result["type_accuracy"], indent=1))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
