"""``dexfactory tactile ...``: render a grasp's (or a simple press's) tactile maps as a PNG panel."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import numpy as np
import typer

from dexfactory.errors import DataError, DexfactoryError

app = typer.Typer(help="Tactile proxies: per-fingertip depth and contact maps.", no_args_is_help=True)


@app.callback()
def _group() -> None:
    """Tactile proxies: per-fingertip depth and contact maps (keeps ``show`` a sub-command)."""


def _load_grasp(path: Path, row: int) -> dict[str, np.ndarray]:
    """A grasp from a shard (``.h5``, row ``row``) or a YAML/JSON file with root_pos, root_quat, q."""
    if path.suffix in (".h5", ".hdf5"):
        from dexfactory.data.shards import read_shard

        columns, _ = read_shard(path)
        n = len(columns["root_pos"])
        if not 0 <= row < n:
            raise DataError(f"{path}: row {row} out of range; the shard has {n} grasps")
        out = {k: np.asarray(columns[k][row], float) for k in ("root_pos", "root_quat", "squeeze_q")}
        out["q"] = out.pop("squeeze_q")
        if "object_scale" in columns:
            out["object_scale"] = float(columns["object_scale"][row])
        return out
    if path.suffix == ".json":
        try:
            raw = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise DataError(f"{path}: cannot read the grasp JSON ({exc})") from exc
    else:
        from dexfactory.yamlconfig import read_yaml

        raw = read_yaml(path)
    q = raw.get("q", raw.get("squeeze_q", raw.get("grasp_q")))
    missing = [k for k, v in (("root_pos", raw.get("root_pos")), ("root_quat", raw.get("root_quat")), ("q", q)) if v is None]
    if missing:
        raise DataError(f"{path}: missing field(s) {missing}; a grasp file needs root_pos, root_quat and q (or squeeze_q)")
    out = {"root_pos": np.asarray(raw["root_pos"], float), "root_quat": np.asarray(raw["root_quat"], float), "q": np.asarray(q, float)}
    if "object_scale" in raw:
        out["object_scale"] = float(raw["object_scale"])
    return out


@app.command()
def show(
    hand: str = typer.Option("allegro", help="hand name or path to a hand directory"),
    object_id: str = typer.Option("tennis_ball", "--object", help="object id in the object set"),
    object_set: str = typer.Option("household", "--set", help="object set name or YAML path"),
    out: Path = typer.Option(Path("tactile.png"), help="PNG to write"),
    grasp: Optional[Path] = typer.Option(None, help="grasp to render: shard .h5 (with --row) or YAML/JSON (root_pos, root_quat, q)"),
    row: int = typer.Option(0, help="row of the shard given by --grasp"),
    finger: str = typer.Option("index", help="press mode: the finger whose pad the object is pressed into"),
    depth_mm: float = typer.Option(1.0, "--depth-mm", help="press mode: indentation in mm (negative: a gap)"),
    scale: float = typer.Option(1.0, help="object scale (a grasp file's object_scale wins)"),
    width: int = typer.Option(32, help="taxels along pad x"),
    height: int = typer.Option(24, help="taxels along pad y"),
    noise: str = typer.Option("none", help="noise preset in randomization/tactile (none, digit, worn_gel) or a path"),
    seed: int = typer.Option(0, help="seed of the noise draw"),
) -> None:
    """Render tactile maps (depth, contact, GelSight-like proxy) of a grasp or a press as a PNG.

    Without --grasp the object is pressed --depth-mm into the --finger pad of the hand at
    mid-range joints (open hand: joints clipped to 0).
    """
    import jax

    from dexfactory.scene.hands import load_hand
    from dexfactory.scene.objects import get_object
    from dexfactory.tactile.config import TactileConfig
    from dexfactory.tactile.mujoco_io import render_from_mujoco, render_grasps, sensor_specs
    from dexfactory.tactile.noise import degrade_frame, load_noise_preset
    from dexfactory.tactile.panel import tactile_panel
    from dexfactory.tactile.press import press_scene

    the_hand = load_hand(hand)
    obj = get_object(object_id, object_set)
    config = TactileConfig(width=width, height=height)
    preset = load_noise_preset(noise)
    sensors = sensor_specs(the_hand)
    if grasp is not None:
        g = _load_grasp(grasp, row)
        if g["q"].shape != (the_hand.dof,):
            raise DexfactoryError(f"{grasp}: q has {g['q'].shape} values, hand {the_hand.name} has {the_hand.dof} joints")
        frame = render_grasps(the_hand, obj, g["root_pos"][None], g["root_quat"][None], g["q"][None],
                              g.get("object_scale", scale), config)
        frame = type(frame)(*(a[0] for a in frame))
        title = f"{the_hand.name} / {obj.id}: grasp {grasp.name}" + (f" row {row}" if grasp.suffix in (".h5", ".hdf5") else "")
    else:
        q = np.clip(np.zeros(the_hand.dof), the_hand.safe_lower, the_hand.safe_upper)
        scene, data = press_scene(the_hand, obj, finger, depth_mm * 1e-3, q=q, scale=scale)
        frame = render_from_mujoco(scene.model, data, the_hand, obj, scale, config)
        title = f"{the_hand.name} / {obj.id}: pressed {depth_mm:g} mm into the {finger} pad"
    if not preset.is_identity:
        sizes = np.stack([s.size for s in sensors])
        frame = degrade_frame(frame, preset, jax.random.key(seed), config, pad_size=tuple(sizes[0])).numpy()
        title += f" (noise: {preset.name})"
    written = tactile_panel(frame, [s.finger for s in sensors], out, config=config,
                            pad_size=np.stack([s.size for s in sensors]), title=title)
    typer.echo(f"wrote {written}  forces (N): " + ", ".join(f"{s.finger} {f:.2f}" for s, f in zip(sensors, frame.force)))
