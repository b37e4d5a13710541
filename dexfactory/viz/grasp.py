"""A PNG of one stored grasp: the hand closed on its object, rendered headless with MuJoCo."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dexfactory.errors import DataError

STAGES = ("pregrasp_q", "grasp_q", "squeeze_q")


def grasp_image(run: str | Path, index: int, *, stage: str = "grasp_q", object_set: str | None = None,
                size: int = 400) -> tuple[np.ndarray, dict]:
    """Render grasp ``index`` of a synthesis job (or one shard) from three orbit views.

    Args:
        run: a synthesis job directory (its manifest names the object set) or a ``grasps-*.h5`` shard.
        index: the row, counted over the job's shards in manifest order.
        stage: which joint vector to pose the hand at: ``pregrasp_q``, ``grasp_q`` or ``squeeze_q``.
        object_set: the object set holding the grasp's object (default: the job's, else household).
        size: pixels per view (square).

    Returns:
        The image (size, 3 * size, 3) uint8 and a dict describing the grasp (for a caption).
    """
    import mujoco  # noqa: PLC0415

    from dexfactory.data import open_grasps  # noqa: PLC0415
    from dexfactory.scene.assemble import assemble  # noqa: PLC0415
    from dexfactory.scene.hands import load_hand  # noqa: PLC0415
    from dexfactory.scene.objects import get_object  # noqa: PLC0415
    from dexfactory.taxonomy import grasp_type  # noqa: PLC0415
    from dexfactory.viz.render import render_views  # noqa: PLC0415

    if stage not in STAGES:
        raise DataError(f"--stage {stage!r}: choose one of {', '.join(STAGES)}")
    table = open_grasps(run)
    n = len(table)
    if not 0 <= index < n:
        raise DataError(f"{run}: grasp index {index} out of range; it holds {n} grasps (0..{n - 1})")
    row = {k: v[index] for k, v in table.columns.items()}
    if object_set is None:
        object_set = (table.manifest or {}).get("config", {}).get("objects", "household")
    hand = load_hand(str(row["hand"]))
    obj = get_object(str(row["object_id"]), set=object_set)
    scale = float(row.get("object_scale", 1.0))
    scene = assemble(hand, obj, scale=scale)
    model = scene.model
    data = mujoco.MjData(model)
    root_pos, root_quat = np.asarray(row["root_pos"], float), np.asarray(row["root_quat"], float)
    data.qpos[:] = scene.initial_qpos(np.asarray(row[stage], float)[None], root_pos=root_pos, root_quat=root_quat)[0]
    data.mocap_pos[:] = root_pos
    data.mocap_quat[:] = root_quat
    mujoco.mj_forward(model, data)
    # The object's geoms are colliders (group 3, hidden by render_views): show them as visuals.
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "object")
    model.geom_group[model.geom_bodyid == body] = 1
    # Look at the midpoint of the object (at the origin, the grasp's frame) and the palm.
    lookat = 0.5 * root_pos
    distance = 0.24 + 1.0 * obj.nominal_size * scale
    image = render_views(model, data, lookat=tuple(lookat), distance=distance, size=(size, size))
    t = int(row["grasp_type"])
    try:
        tname = grasp_type(t).name
    except Exception:  # an id the taxonomy does not know still renders
        tname = "?"
    info = {"index": index, "hand": hand.name, "object_id": obj.id, "object_scale": scale, "grasp_type": t,
            "grasp_name": tname, "stage": stage, "success": bool(row.get("success", False)),
            "soft_success": float(row.get("soft_success", np.nan))}
    return image, info


def write_grasp_png(run: str | Path, index: int, out: str | Path, **kwargs) -> Path:
    """Write the :func:`grasp_image` of grasp ``index`` with a caption line, atomically.

    Args:
        run: a synthesis job directory or a shard.
        index: the grasp row.
        out: the PNG to write.
        **kwargs: passed to :func:`grasp_image` (``stage``, ``object_set``, ``size``).

    Returns:
        ``out``.
    """
    from PIL import Image, ImageDraw  # noqa: PLC0415

    from dexfactory.viz.render import save_png  # noqa: PLC0415

    image, info = grasp_image(run, index, **kwargs)
    caption = (f"grasp {info['index']}: {info['hand']} / {info['object_id']} x{info['object_scale']:.2f}   "
               f"Feix {info['grasp_type']} {info['grasp_name']}   {info['stage']}   "
               f"validated: {'yes' if info['success'] else 'no'} (soft {info['soft_success']:.2f})")
    canvas = Image.new("RGB", (image.shape[1], image.shape[0] + 24), (255, 255, 255))
    canvas.paste(Image.fromarray(image), (0, 24))
    ImageDraw.Draw(canvas).text((8, 6), caption, fill=(20, 20, 20))
    return save_png(np.asarray(canvas), out)
