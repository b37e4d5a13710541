"""``dexfactory train``, ``dexfactory finetune`` and ``dexfactory evaluate``: the grasp generator's commands.

Registered as top-level commands by ``dexfactory.cli._add_stage_apps``; each imports JAX and
flax only when it runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.console import Console

console = Console(stderr=True, soft_wrap=True)  # paths in messages stay whole off a TTY


def _train_overrides(steps, batch_size, learning_rate, seed) -> dict:
    return {"steps": steps, "batch_size": batch_size, "learning_rate": learning_rate, "seed": seed}


def _print_summary(summary) -> None:
    m = summary.metrics
    what = "complete, nothing to train" if summary.resumed_from >= summary.steps else (
        f"resumed at step {summary.resumed_from}" if summary.resumed_from else "trained")
    console.print(f"{summary.run_dir}: {what}, {summary.steps} steps [{summary.seconds:.0f} s this run]; "
                  f"{m['eval_on']} flow loss {m['eval_flow_loss']:.4f}, joint loss {m['eval_joint_loss']:.4f}; "
                  f"metrics in {summary.run_dir / 'metrics.jsonl'}")


def train_cmd(
    data: Path = typer.Option(..., "--data", help="synthesis job directory, one grasps-*.h5 shard, or a hybrid build"),
    out: Path = typer.Option(..., "--out", help="run directory (model.json, checkpoints/, metrics.jsonl, summary.json)"),
    config: str = typer.Option("default", "--config", help="recipe name in real_finetune/learn/ or a YAML path"),
    steps: Optional[int] = typer.Option(None, help="training steps [recipe]"),
    batch_size: Optional[int] = typer.Option(None, "--batch-size", help="rows per step [recipe]"),
    learning_rate: Optional[float] = typer.Option(None, "--lr", help="peak learning rate [recipe]"),
    seed: Optional[int] = typer.Option(None, help="seed of initialisation, batches and noise [recipe]"),
    type_blind: bool = typer.Option(False, "--type-blind", help="train the type-blind baseline (no type conditioning)"),
    quiet: bool = typer.Option(False, "--quiet", help="no progress display"),
    log_json: bool = typer.Option(False, "--log-json", help="progress as JSON lines (also DEXFACTORY_LOG_JSON=1)"),
) -> None:
    """Train the type-conditioned grasp generator on a synthesis job; the same command resumes a killed run."""
    from dexfactory.learn.config import load_learn_config
    from dexfactory.learn.trainer import train

    cfg = load_learn_config(config, **_train_overrides(steps, batch_size, learning_rate, seed))
    if type_blind:
        cfg = cfg.model_copy(update={"model": cfg.model.model_copy(update={"type_conditioning": False})})
    _print_summary(train(data, cfg, out, display="none" if quiet else ("json" if log_json else "auto"), console=console))


def finetune_cmd(
    from_run: Path = typer.Option(..., "--from", help="pretrained run directory (written by `dexfactory train`)"),
    data: Path = typer.Option(..., "--data", help="grasp set to fine-tune on: a hybrid build (`dexfactory mix` --out), "
                                                  "a synthesis job or one shard"),
    out: Optional[Path] = typer.Option(None, "--out", help="run directory [<from>-finetune]"),
    config: str = typer.Option("finetune", "--config", help="recipe name in real_finetune/learn/ or a YAML path"),
    steps: Optional[int] = typer.Option(None, help="fine-tuning steps [recipe]"),
    batch_size: Optional[int] = typer.Option(None, "--batch-size", help="rows per step [recipe]"),
    learning_rate: Optional[float] = typer.Option(None, "--lr", help="peak learning rate [recipe]"),
    seed: Optional[int] = typer.Option(None, help="seed [recipe]"),
    quiet: bool = typer.Option(False, "--quiet", help="no progress display"),
) -> None:
    """Fine-tune a pretrained generator on another grasp set (resumable like `train`)."""
    from dexfactory.learn.config import load_learn_config
    from dexfactory.learn.trainer import train

    cfg = load_learn_config(config, **_train_overrides(steps, batch_size, learning_rate, seed))
    out = out or from_run.with_name(from_run.name + "-finetune")
    _print_summary(train(data, cfg, out, init_from=from_run, display="none" if quiet else "auto", console=console))


def evaluate_cmd(
    ckpt: Path = typer.Option(..., "--ckpt", help="run directory (its last checkpoint is evaluated)"),
    objects: str = typer.Option("heldout", "--objects", help="'heldout' (the run's held-out objects), 'train', "
                                                              "comma-separated object ids, or an object set name/path"),
    per_type: int = typer.Option(8, "--per-type", min=1, help="grasps generated per type and object"),
    types: Optional[str] = typer.Option(None, "--types", help="Feix ids/names, comma-separated [the run's types]"),
    validate: bool = typer.Option(True, "--validate/--no-validate", help="run the six-direction test on the grasps"),
    engine: str = typer.Option("cpu", help="cpu | mjx"),
    replicas: int = typer.Option(0, min=0, help="randomised replicas per grasp (soft success)"),
    randomization: str = typer.Option("default", help="randomisation preset of the replicas"),
    scale: float = typer.Option(1.0, help="object scale the grasps are generated for"),
    reality: Optional[str] = typer.Option(None, "--reality", help="also replay each grasp on the sim stand-in under "
                                                                  "this reality profile (e.g. default): sim-to-real success"),
    seed: int = typer.Option(0),
    out: Optional[Path] = typer.Option(None, "--out", help="report JSON [<ckpt>/eval.json]"),
) -> None:
    """Generate grasps per type on held-out objects; report six-direction success, diversity and type accuracy."""
    from rich.progress import Progress
    from rich.table import Table

    from dexfactory.learn.evaluation import Generator, evaluate, resolve_objects, write_report
    from dexfactory.taxonomy import parse_types

    gen = Generator(ckpt)
    objs = resolve_objects(objects, gen.record)
    type_ids = [t.id for t in parse_types(types)] if types else None
    with Progress(console=console, transient=True) as bar:
        task = bar.add_task("generating and validating", total=len(objs))
        report = evaluate(gen, objs, per_type=per_type, types=type_ids, validate=validate, engine=engine, replicas=replicas,
                          randomization=randomization, scale=scale, seed=seed, reality=reality,
                          on_object=lambda oid, done, total: bar.update(task, completed=done, description=f"done {oid}"))
    table = Table(title=f"{ckpt} on {', '.join(report.objects)} ({per_type} grasps per type and object"
                        + (", type-blind run" if not gen.conditioned else "") + ")")
    cols = ["type", "generated", "success"] + ([f"stand-in ({reality})"] if reality else []) + [
        "type accuracy", "diversity pos (mm)", "rot (deg)", "joints (rad)"]
    for col in cols:
        table.add_column(col)
    fmt = lambda v: "-" if v is None else f"{100 * v:.0f} %"  # noqa: E731
    for t, r in report.per_type.items():
        d = r["diversity"]
        real = [fmt(r["real_success"])] if reality else []
        table.add_row(f"{t} {r['name']}", str(r["generated"]), fmt(r["success"]), *real, fmt(r["type_accuracy"]),
                      f"{d['pos_mm']:.1f}", f"{d['rot_deg']:.1f}", f"{d['q_rad']:.3f}")
    o = report.overall
    table.add_row("all", str(o["generated"]), fmt(o["success"]), *([fmt(o["real_success"])] if reality else []),
                  fmt(o["type_accuracy"]), "", "", "")
    out_console = Console(soft_wrap=True)
    if not out_console.is_terminal:
        out_console.width = 140  # a log or pipe: keep the table's columns whole
    out_console.print(table)
    console.print(f"wrote {write_report(report, out or ckpt / 'eval.json')}")
