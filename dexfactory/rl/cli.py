"""``dexfactory rl``: train a grasp-and-lift policy with brax PPO, roll it out as episodes, evaluate it (command code)."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console

app = typer.Typer(no_args_is_help=True, add_completion=False)


def _config(path: Path | None, grasps: Path | None, seed: int | None):
    import pydantic

    from dexfactory.errors import ConfigError
    from dexfactory.rl.config import RLConfig
    from dexfactory.yamlconfig import format_validation_error

    overrides = {"grasps": str(grasps) if grasps else None, "seed": seed}
    if path:
        return RLConfig.from_yaml(path, **overrides)
    try:
        return RLConfig(**{k: v for k, v in overrides.items() if v is not None})
    except pydantic.ValidationError as exc:
        raise ConfigError(format_validation_error("dexfactory rl train flags", exc)) from None


def _need_brax() -> None:
    from dexfactory.errors import ConfigError

    try:
        import brax  # noqa: F401
    except ImportError:
        raise ConfigError("dexfactory rl needs brax: pip install -e \".[rl]\"") from None


@app.command("train")
def train_cmd(
    out: Path = typer.Option(..., "--out", help="run directory (the same command resumes a killed run)"),
    hand: str = typer.Option("allegro", help="hand whose grasps seed the resets (allegro, leap, shadow)"),
    types: str = typer.Option(None, help="'all', power|intermediate|precision, or Feix ids/names, comma-separated [all]"),
    config: Path = typer.Option(None, help="RLConfig YAML (env, ppo, seed, grasps; flags override it)"),
    grasps: Path = typer.Option(None, help="synthesis job directory (its validated grasps)"),
    seed: int = typer.Option(None, help="training seed [0]"),
    quiet: bool = typer.Option(False, help="no progress display"),
    log_json: bool = typer.Option(False, "--log-json", help="progress as JSON lines (also DEXFACTORY_LOG_JSON=1)"),
) -> None:
    """Train a grasp-and-lift policy (MJX environment, brax PPO); metrics.jsonl and checkpoints in --out."""
    from dexfactory.progress import JobProgress
    from dexfactory.rl.train import train

    _need_brax()
    cfg = _config(config, grasps, seed)
    spec = None if types in (None, "all") else types
    console = Console(soft_wrap=True)
    with JobProgress("rl train", cfg.ppo.num_timesteps, unit="env steps", mode="none" if quiet else "auto",
                     console=console, log_json=log_json) as bar:
        bar.update(status="compiling (minutes on a CPU)")

        def progress(step, total, line):
            bar.update(step, status=f"return {line['sum_reward']:.2f}, success {line['success']:.2f}",
                       ret=line["sum_reward"], success=line["success"])

        try:
            summary = train(out, hand=hand, types=spec, config=cfg, grasps=grasps, progress=progress)
        except KeyboardInterrupt:
            console.print(f"interrupted: run the same command again to resume from the newest checkpoint in {out}")
            raise typer.Exit(130) from None
    last = summary.metrics[-1] if summary.metrics else None
    tail = f"; last return {last['sum_reward']:.2f}, success {last['success']:.2f}" if last else ""
    console.print(f"{summary.steps} env steps in {out} (resumed from {summary.resumed_from}) in "
                  f"{summary.seconds:.0f} s{tail}")


@app.command("rollout")
def rollout_cmd(
    ckpt: Path = typer.Option(..., "--ckpt", help="run directory (newest checkpoint) or checkpoints/<step>"),
    n: int = typer.Option(..., "--n", min=1, help="episodes to write"),
    out: Path = typer.Option(..., "--out", help="episode directory"),
    seed: int = typer.Option(0, help="reset seed"),
) -> None:
    """Roll out a trained policy (deterministic) as sim episodes (`dexfactory check-episodes` reads them)."""
    from dexfactory.rl.rollout import rollout

    _need_brax()
    s = rollout(ckpt, n, out, seed=seed)
    Console(soft_wrap=True).print(f"{len(s.written)} episodes in {out}, {s.successes} lifted and held; "
                                  f"policy {s.policy_id}")


@app.command("evaluate")
def evaluate_cmd(
    ckpt: Path = typer.Option(..., "--ckpt", help="run directory (newest checkpoint) or checkpoints/<step>"),
    n: int = typer.Option(..., "--n", min=1, help="episodes per grasp type, in sim and on the stand-in each"),
    out: Path = typer.Option(..., "--out", help="directory for trials.jsonl, evaluate.json, evaluate.md"),
    profile: str = typer.Option("default", "--profile", help="the stand-in's reality profile (real_finetune/reality/)"),
    hardware: str = typer.Option(None, help="the stand-in's hardware profile [the sim profile of the run's hand]"),
    randomization: str = typer.Option(None, help="preset of the sim worlds [the run's env.randomization]"),
    seed: int = typer.Option(0, help="seed of the sim worlds and resets"),
) -> None:
    """Lift-and-hold success per grasp type in sim (MJX, randomised) and on the real module's stand-in."""
    from dexfactory.rl.evaluate import evaluate

    _need_brax()
    console = Console(soft_wrap=True)
    console.print("compiling the environment and policy (minutes on a CPU)")
    s = evaluate(ckpt, n, out, seed=seed, randomization=randomization, hardware=hardware, reality=profile,
                 progress=lambda done, total, phase: console.print(f"{phase}: {done}/{total} episodes"))
    sim = sum(t["sim_success"] for t in s.trials)
    real = sum(t["real_success"] for t in s.trials)
    console.print(f"{len(s.trials)} episodes: sim success {sim}/{len(s.trials)}, stand-in {real}/{len(s.trials)}; "
                  f"per-type table in {out / 'evaluate.md'} (`dexfactory gaps {out}` reads it too)")
