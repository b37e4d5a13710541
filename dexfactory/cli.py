"""The ``dexfactory`` command.

Every stage contributes its commands from its own module; this file wires them together and
turns a :class:`~dexfactory.errors.DexfactoryError` into one message and exit status 2.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

# MuJoCo picks its GL backend when first imported: headless by default for the CLI.
if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import typer
from rich.console import Console
from rich.progress import Progress
from rich.table import Table

from dexfactory.errors import ConfigError, DexfactoryError, UnknownNameError, print_user_error

app = typer.Typer(
    help="dexfactory: taxonomy grasp synthesis, physical validation, tactile proxies and real-robot collection for dexterous hands.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
scenes_app = typer.Typer(help="The scene library: hands and objects.", no_args_is_help=True)
app.add_typer(scenes_app, name="scenes")
console = Console(soft_wrap=True)  # messages carry paths: never break them at 80 columns off a TTY


@scenes_app.command("list")
def scenes_list() -> None:
    """List the hands and object sets shipped with dexfactory."""
    from dexfactory.scene.hands import list_hands, load_hand
    from dexfactory.scene.objects import list_object_sets, load_object_set

    table = Table(title="hands")
    for col in ("name", "dof", "fingers", "tactile sensors"):
        table.add_column(col)
    for name in list_hands():
        h = load_hand(name)
        table.add_row(name, str(h.dof), ", ".join(h.config.fingers), ", ".join(s.finger for s in h.config.tactile_sensors))
    console.print(table)
    for set_name in list_object_sets():
        objs = load_object_set(set_name)
        t = Table(title=f"object set '{set_name}' ({len(objs)} objects)")
        for col in ("id", "category", "size (m)", "mass (kg)", "parts"):
            t.add_column(col)
        for o in objs:
            t.add_row(o.id, o.category, f"{o.nominal_size:.3f}", f"{o.mass:.3f}", ", ".join(p.kind for p in o.parts))
        console.print(t)


@scenes_app.command("show")
def scenes_show(
    name: str = typer.Argument(..., help="a hand (allegro, leap, a hand directory or its hand.yaml, menagerie:<name>), an object id, or a mesh file (OBJ/STL/GLB)"),
    out: Path = typer.Option(None, help="PNG to write (default: <name>.png)"),
    object_set: str = typer.Option("household", help="object set to look the object up in"),
) -> None:
    """Describe a hand or an object and write a PNG rendered headless."""
    import mujoco

    from dexfactory.scene.hands import list_hands, load_hand
    from dexfactory.scene.objects import get_object
    from dexfactory.scene.hands import HAND_YAML
    from dexfactory.viz.render import model_framing, render_views, save_png

    out = out or Path(f"{name.replace(':', '_').replace('/', '_')}.png")
    if name in list_hands() or name.startswith("menagerie:") or Path(name).is_dir() or Path(name).name == HAND_YAML:
        hand = load_hand(name)
        model = hand.model()
        data = mujoco.MjData(model)
        mid = 0.5 * (hand.safe_lower + hand.safe_upper)
        data.qpos[: hand.dof] = 0.0
        qadr = [model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in hand.joint_names]
        data.qpos[qadr] = np.clip(0.3 * mid, hand.lower, hand.upper)
        mujoco.mj_forward(model, data)
        table = Table(title=f"hand {hand.name}: {hand.dof} joints (hand.yaml order)")
        for col in ("joint", "lower", "upper", "safe lower", "safe upper"):
            table.add_column(col)
        for i, j in enumerate(hand.joint_names):
            table.add_row(j, *(f"{v[i]:+.3f}" for v in (hand.lower, hand.upper, hand.safe_lower, hand.safe_upper)))
        console.print(table)
        lookat, distance = model_framing(model, data)
        image = render_views(model, data, lookat=lookat, distance=distance)
    else:
        if Path(name).suffix.lower() in (".obj", ".stl", ".glb", ".gltf", ".ply", ".off"):
            from dexfactory.scene.meshes import import_mesh

            obj = import_mesh(name)
        else:
            obj = None
        try:
            obj = obj or get_object(name, set=object_set)
        except UnknownNameError as exc:
            raise UnknownNameError(f"{name!r} is neither a hand ({', '.join(list_hands())}) nor an object: {exc}") from exc
        spec = mujoco.MjSpec()
        spec.worldbody.add_light(pos=[0.3, -0.3, 0.8], dir=[-0.3, 0.3, -0.8])
        obj.add_to_body(spec, spec.worldbody.add_body(name="object"), scale=1.0)
        for g in spec.geoms:
            g.group = 1
        model = spec.compile()
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        console.print(f"object [bold]{obj.id}[/] ({obj.category}): size {obj.nominal_size:.3f} m, mass {obj.mass:.3f} kg, parts: " + ", ".join(p.kind for p in obj.parts))
        lookat, distance = model_framing(model, data)
        image = render_views(model, data, lookat=lookat, distance=distance)
    console.print(f"wrote {save_png(image, out)}")


@app.command("validate")
def validate_cmd(
    grasps: str = typer.Argument("examples", help="YAML grasp list, a synthesis job directory (or one of its shards), "
                                                  "or 'examples' for the bundled examples"),
    engine: str = typer.Option("cpu", help="cpu | mjx"),
    impl: str = typer.Option(None, help="mjx implementation: jax | warp"),
    replicas: int = typer.Option(4, min=0, help="randomised replicas per grasp (soft success)"),
    randomization: str = typer.Option("default", help="randomisation preset name or YAML path"),
    hard: bool = typer.Option(False, help="Dexonomy 'hard' variant: half friction"),
    full_protocol: bool = typer.Option(False, "--full-protocol",
                                       help="run every push for its whole 2 s (no early or settle stop), so a late "
                                            "slip after an apparent settle is caught"),
    sample: int = typer.Option(None, min=1, help="stored grasps only: re-validate this many, spread over the grasp types"),
    grasp_type: str = typer.Option(None, "--type", help="stored grasps only: one grasp type (Feix id or name)"),
    seed: int = typer.Option(0),
    out: Path = typer.Option(None, help="write per-grasp results as JSON here"),
    log_json: bool = typer.Option(False, "--log-json", help="progress as JSON lines on stderr (also DEXFACTORY_LOG_JSON=1)"),
) -> None:
    """Run the six-direction disturbance test on grasps and print per-grasp results.

    Stored grasps of a synthesis job are re-validated on a fresh scene and compared with their
    stored nominal labels (per type), e.g. a GPU job's grasps on the cpu engine.
    """
    from dexfactory.scene.hands import load_hand
    from dexfactory.scene.objects import get_object
    from dexfactory.sim import make_backend
    from dexfactory.taxonomy import grasp_type as feix
    from dexfactory.validate import DIRECTION_NAMES, ValidationProtocol, disturbance_test
    from dexfactory.validate.grasp_files import is_stored_grasps, load_grasp_file, load_stored_grasps, resolve_grasp_file

    def type_label(t: int) -> str:
        return f"type {t} {feix(t).name}"

    path = resolve_grasp_file(grasps)
    stored = is_stored_grasps(path)
    if not stored and (sample is not None or grasp_type is not None):
        raise ConfigError(f"{path}: --sample and --type select stored grasps of a synthesis job; a YAML grasp list is run whole")
    groups = load_stored_grasps(path, sample=sample, seed=seed, grasp_type=grasp_type) if stored else load_grasp_file(path)
    for g in groups:  # every group's dof checked before any physics runs
        load_hand(g.hand).check_joint_vectors(f"{path} (hand {load_hand(g.hand).name}, object {g.object})", pregrasp_q=g.grasps.pregrasp_q,
                                              grasp_q=g.grasps.grasp_q, squeeze_q=g.grasps.squeeze_q)
    backend = make_backend(engine, impl=impl)
    protocol = ValidationProtocol(hard=hard, early_stop=not full_protocol, settle_stop=not full_protocol)
    table = Table(title=f"six-direction test of {path.name} on {backend.name}" + (" (hard)" if hard else "")
                  + (" (full protocol)" if full_protocol else ""))
    for col in ("#", "hand", "object", "success", "soft", "max disp (mm)", "max rot (deg)", "worst push", "stored" if stored else "expected"):
        table.add_column(col)
    rows, n_ok, n_agree, n_expected, i = [], 0, 0, 0, 0
    per_type: dict[int, list[int]] = {}  # Feix id -> [checked, stored pass, fresh pass, agree]
    from dexfactory.progress import JobProgress

    with JobProgress("validate", sum(len(g) for g in groups), unit="grasps", log_json=log_json) as progress:
        for g in groups:
            hand = load_hand(g.hand)
            obj = get_object(g.object, set=g.object_set)
            res = disturbance_test(hand, obj, g.grasps, engine=backend, replicas=replicas, randomization=randomization,
                                   protocol=protocol, seed=seed)
            for k, (expected, gtype, note) in enumerate(zip(g.expected_success, g.grasp_type, g.note)):
                i += 1
                ok = bool(res.success[k])
                worst = int(np.argmax(res.disp[k]))
                n_ok += ok
                if expected is not None:
                    n_expected += 1
                    n_agree += ok == expected
                    if gtype is not None:
                        c = per_type.setdefault(gtype, [0, 0, 0, 0])
                        c[:] = [c[0] + 1, c[1] + expected, c[2] + ok, c[3] + (ok == expected)]
                table.add_row(
                    str(i), hand.name, g.object,
                    "[green]pass[/]" if ok else "[red]fail[/]",
                    f"{res.soft_success[k]:.2f}",
                    f"{1000 * res.disp[k].max():.1f}", f"{res.rot_deg[k].max():.1f}",
                    DIRECTION_NAMES[worst],
                    "" if expected is None else ("pass" if expected else "fail"),
                )
                rows.append({
                    "hand": hand.name, "object": g.object, "success": ok, "soft_success": float(res.soft_success[k]),
                    "disp_m": res.disp[k].tolist(), "rot_deg": res.rot_deg[k].tolist(), "expected_success": expected,
                    "grasp_type": gtype, "note": note,
                })
            progress.update(advance=len(g), status=f"{g.hand} on {g.object}")
    console.print(table)
    if per_type:
        summary = Table(title="stored labels against this re-validation, per grasp type")
        for col in ("type", "checked", "stored pass", "pass now", "agree"):
            summary.add_column(col)
        for t in sorted(per_type):
            c = per_type[t]
            summary.add_row(type_label(t), str(c[0]), str(c[1]), str(c[2]), f"{c[3]}/{c[0]}" + ("" if c[3] == c[0] else " [red]differ[/]"))
        console.print(summary)
    console.print(f"{n_ok}/{i} grasps pass" + (f"; {n_agree}/{n_expected} match their {'stored' if stored else 'expected'} label" if n_expected else ""))
    if out:
        tmp = out.with_suffix(".tmp")
        tmp.write_text(json.dumps({"file": str(path), "engine": backend.name, "replicas": replicas, "results": rows,
                                   "per_type": {type_label(t): dict(zip(("checked", "stored_pass", "pass", "agree"), c))
                                                for t, c in sorted(per_type.items())}},
                                  indent=1))
        tmp.replace(out)
        console.print(f"wrote {out}")


@app.command("build-warp-kernels")
def build_warp_kernels_cmd(
    hand: str = typer.Option("allegro", help="hand name or path"),
    objects: str = typer.Option("household", help="object set name or path"),
    arch: int = typer.Option(90, help="CUDA architecture (90 = H100/H200, 80 = A100)"),
    cache_dir: Path = typer.Option(None, "--cache-dir", help="write the kernel cache here (default: Warp's, ~/.cache/warp)"),
) -> None:
    """Compile MJX-Warp's CUDA kernels for a GPU ahead of time, on any machine (no GPU needed).

    Copy the cache to a fresh GPU machine's Warp kernel cache (or build a container image with
    it) and its first synthesis chunk skips minutes of kernel builds.
    """

    from dexfactory.scene.hands import load_hand
    from dexfactory.scene.objects import load_object_set
    from dexfactory.warp_kernels import build_warp_kernels

    with Progress(console=console, transient=True) as progress:
        task = progress.add_task("running each object's scenes on the CPU, then compiling modules", total=None)
        built = build_warp_kernels(load_hand(hand), load_object_set(objects), arch=arch, cache_dir=cache_dir,
                                   on_module=lambda name: progress.update(task, description=f"compiled {name}"))
    where = cache_dir or "Warp's kernel cache"
    console.print(f"{len(built)} CUDA modules for sm_{arch} in {where}")


def _add_stage_apps() -> None:
    """Wire the stage sub-commands; each lives in its stage's package and imports lazily."""
    from dexfactory.data.export.cli import app as export_app
    from dexfactory.mix.cli import register as register_mix
    from dexfactory.learn.cli import evaluate_cmd, finetune_cmd, train_cmd
    from dexfactory.real.cli import app as real_app
    from dexfactory.rl.cli import app as rl_app
    from dexfactory.scene.cli import app as hands_app
    from dexfactory.scene.objects_cli import app as objects_app
    from dexfactory.synth.cli import app as synth_app
    from dexfactory.synth.templates_cli import app as templates_app
    from dexfactory.tactile.cli import app as tactile_app
    from dexfactory.viz.cli import app as viz_app

    app.add_typer(synth_app, name="synth", help="Grasp synthesis")
    app.add_typer(hands_app, name="hands", help="Check a hand against the conventions")
    app.add_typer(objects_app, name="objects", help="Object sets: generate procedural families, import user meshes")
    app.add_typer(templates_app, name="templates", help="Grasp templates")
    app.add_typer(tactile_app, name="tactile", help="Tactile proxies")
    app.add_typer(real_app, name="real", help="Real-robot collection")
    app.add_typer(export_app, name="export", help="Export episodes to LeRobot / RLDS / robomimic")
    app.add_typer(viz_app, name="viz", help="Episode videos and grasp pictures")
    app.add_typer(rl_app, name="rl", help="Grasp-and-lift policies: brax PPO on MJX, rollouts as episodes")
    register_mix(app)
    from dexfactory.data import cli as data_cli
    from dexfactory.episodes.cli import episodes

    app.command("episodes")(episodes)
    app.command("check-episodes")(data_cli.check_episodes)
    app.command("check")(data_cli.check)
    app.command("split")(data_cli.split)
    app.command("datasheet")(data_cli.datasheet)
    app.command("train")(train_cmd)
    app.command("finetune")(finetune_cmd)
    app.command("evaluate")(evaluate_cmd)


def main() -> None:
    """Entry point: run the app; user errors print one line and exit 2."""
    try:
        _add_stage_apps()
        app()
    except DexfactoryError as exc:
        print_user_error(exc)
        sys.exit(2)


if __name__ == "__main__":
    main()
