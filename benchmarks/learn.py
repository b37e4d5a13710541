"""Learning-check benchmark: does type conditioning work, and how do generated grasps validate?

    python benchmarks/learn.py --work runs/learn-bench [--data RUN] [--recipe small] [--per-type 16]

Trains the generator twice on the same grasps (type-conditioned and type-blind, one recipe),
generates ``--per-type`` grasps of each type on the training objects and reports type accuracy
(nearest shipped template) for both, next to the training data's own; then validates
``--val-per-type`` conditioned grasps per type on the held-out objects with the six-direction
test (cpu engine). Without ``--data`` it makes the small synthesis run of the notebooks
(``dexfactory.learn.small``) in ``--work``. Writes benchmarks/results/learn-<device>.json.

With ``--sim-to-real`` it also runs the sim-to-real step: transfer trials of the job's grasps on
the sim stand-in (``--reality``), a hybrid build from them (``small_hybrid``), the conditioned
run fine-tuned on the hybrid and, as the control, fine-tuned for the same steps on the sim job
alone; all three (pretrained, sim-only fine-tune, hybrid fine-tune) generate grasps on the
held-out objects, replayed on the stand-in under that reality profile: per-type success
(key ``sim_to_real``).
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


def sim_to_real(args, data: Path, pretrained: Path) -> dict:
    """Pretrained vs sim-only fine-tune vs hybrid fine-tune, per type on the stand-in's reality profile."""
    from dexfactory.learn.small import small_hybrid

    t0 = time.perf_counter()
    hyb = small_hybrid(args.work, data, per_type=args.transfer_per_type, reality=args.reality)
    t1 = time.perf_counter()
    ft = load_learn_config(args.finetune_recipe, steps=args.finetune_steps)
    runs = {"pretrained_sim": pretrained,
            "finetuned_sim_only": train(data, ft, args.work / "ft-sim", init_from=pretrained, display="plain").run_dir,
            "finetuned_hybrid": train(hyb["hybrid"], ft, args.work / "ft-hybrid", init_from=pretrained, display="plain").run_dir}
    t2 = time.perf_counter()
    reports = {k: evaluate(d, "heldout", per_type=args.s2r_per_type, validate=True, reality=args.reality)
               for k, d in runs.items()}
    t3 = time.perf_counter()
    hybrid_rows = load_grasp_set(hyb["hybrid"])
    return {
        "reality": args.reality, "objects": reports["pretrained_sim"].objects,
        "per_type_and_object": args.s2r_per_type, "finetune_recipe": ft.train.model_dump(),
        "transfer": {"trials": sum(r.n_real for r in hyb["gaps"] if r.category == "*"),
                     "per_type": [r.to_json() for r in hyb["gaps"] if r.category == "*"]},
        "hybrid": {"samples": hyb["manifest"]["n_samples"], "composition": hyb["manifest"]["composition"],
                   "weights": hyb["manifest"]["weights"], "training_rows": hybrid_rows.sources},
        "results": {k: {"overall": {"stand_in_success": r.overall["real_success"], "sim_success": r.overall["success"],
                                    "type_accuracy": r.overall["type_accuracy"]},
                        "per_type": {str(t): {"name": v["name"], "stand_in_success": v["real_success"],
                                              "sim_success": v["success"], "type_accuracy": v["type_accuracy"]}
                                     for t, v in r.per_type.items()}}
                    for k, r in reports.items()},
        "seconds": {"transfer_and_mix": round(t1 - t0, 1), "finetune_both": round(t2 - t1, 1),
                    "evaluate_three": round(t3 - t2, 1)},
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, required=True, help="directory for the runs")
    ap.add_argument("--data", type=Path, help="synthesis job to train on [the small run, made in --work]")
    ap.add_argument("--recipe", default="small")
    ap.add_argument("--per-type", type=int, default=16)
    ap.add_argument("--val-per-type", type=int, default=8)
    ap.add_argument("--out", type=Path, help="result JSON [benchmarks/results/learn-<device>.json]")
    ap.add_argument("--notes", default="", help="free text stored with the result (e.g. how loaded the machine was)")
    ap.add_argument("--sim-to-real", action="store_true", help="also fine-tune on a hybrid and evaluate on the stand-in")
    ap.add_argument("--reality", default="default", help="reality profile of the stand-in")
    ap.add_argument("--transfer-per-type", type=int, default=8, help="transfer trials per type for the hybrid")
    ap.add_argument("--finetune-recipe", default="finetune")
    ap.add_argument("--finetune-steps", type=int, default=200)
    ap.add_argument("--s2r-per-type", type=int, default=8, help="grasps per type and held-out object on the stand-in")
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
        "sim_to_real": sim_to_real(args, data, cond.run_dir) if args.sim_to_real else None,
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
