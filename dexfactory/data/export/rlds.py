"""RLDS episodes as a TFDS dataset (TFRecord shards + ``dataset_info.json`` + ``features.json``).

The standard RLDS / Open X-Embodiment step carries one 7-DoF end-effector action; a dexterous hand
needs its joint targets, so the features dict here is extended (as the first seed says): the
``action`` is a ``(dof,)`` float32 vector of target joint positions (16 for Allegro and LEAP), and
the observation carries joint positions, joint torques, every camera and every tactile map::

    episode_metadata: file_path, hand, grasp_type, grasp_name, object_id, object_category,
                      operator_id, source, success, practice, metadata_json
    steps (tfds.features.Dataset), per step:
        observation: joint_positions (dof,) f32, joint_torques (dof,) f32,
                     image_<camera> (H, W, 3) uint8 PNG (lossless), tactile_<finger> (h, w) uint8,
                     depth_<camera> (H, W, 1) uint16 PNG, mm (when the episodes have depth)
        action (dof,) f32          target joint positions
        reward f32                 1 on the last step of a successful episode, else 0
        discount f32, is_first, is_last, is_terminal (bool), language_instruction (text), timestamp f64

Joint values are exported as stored (normalised to [-1, 1]); the bounds are in the dataset's
description metadata (``normalization.json`` copied beside the shards). Read back with
``tfds.builder_from_directory(OUT/<name>/<version>).as_dataset(split="train")``. A
``splits.json`` beside the episodes (``dexfactory split``) gives TFDS splits ``train``/``val``/``test``;
without one every episode is in ``train``.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np

from dexfactory.data.export.common import ProgressFn, open_episode_set, staged_output, task_text
from dexfactory.data.episodes import SIDECAR_NAME

DATASET_NAME = "dexfactory_episodes"
VERSION = "1.0.0"


def rlds_features(dof: int, cameras: dict, tactile: dict, depth: dict | None = None):
    """The TFDS features dict of one episode (RLDS, extended to a ``dof``-joint action).

    Args:
        dof: joints of the hand (the action and joint observation width).
        cameras: camera name -> (H, W, 3).
        tactile: finger name -> (h, w).
        depth: camera name -> (H, W) of its uint16 depth maps (mm).

    Returns:
        A ``tfds.features.FeaturesDict``.
    """
    import tensorflow as tf  # noqa: PLC0415  (optional extra)
    import tensorflow_datasets as tfds  # noqa: PLC0415

    F = tfds.features
    obs = {"joint_positions": F.Tensor(shape=(dof,), dtype=tf.float32, doc="normalised to [-1, 1]"),
           "joint_torques": F.Tensor(shape=(dof,), dtype=tf.float32, doc="N m")}
    for cam, shape in cameras.items():
        obs[f"image_{cam}"] = F.Image(shape=tuple(shape), dtype=tf.uint8, encoding_format="png")
    for finger, shape in tactile.items():
        obs[f"tactile_{finger}"] = F.Tensor(shape=tuple(shape), dtype=tf.uint8)
    for cam, shape in (depth or {}).items():
        obs[f"depth_{cam}"] = F.Image(shape=tuple(shape) + (1,), dtype=tf.uint16, encoding_format="png", doc="mm")
    step = F.FeaturesDict({
        "observation": F.FeaturesDict(obs),
        "action": F.Tensor(shape=(dof,), dtype=tf.float32, doc=f"{dof}-DoF target joint positions, normalised"),
        "reward": F.Scalar(dtype=tf.float32), "discount": F.Scalar(dtype=tf.float32),
        "is_first": F.Scalar(dtype=tf.bool), "is_last": F.Scalar(dtype=tf.bool), "is_terminal": F.Scalar(dtype=tf.bool),
        "language_instruction": F.Text(), "timestamp": F.Scalar(dtype=tf.float64),
    })
    meta = F.FeaturesDict({
        "file_path": F.Text(), "hand": F.Text(), "grasp_type": F.Scalar(dtype=tf.int32), "grasp_name": F.Text(),
        "object_id": F.Text(), "object_category": F.Text(), "operator_id": F.Text(), "source": F.Text(),
        "success": F.Scalar(dtype=tf.bool), "practice": F.Scalar(dtype=tf.bool), "metadata_json": F.Text(),
    })
    return F.FeaturesDict({"steps": F.Dataset(step), "episode_metadata": meta})


def _example(ep, es) -> dict:
    T = len(ep.timestamps)
    m = ep.metadata
    success = bool(m.get("success", False))
    reward = np.zeros(T, np.float32)
    reward[-1] = float(success)
    instruction = task_text(m)
    steps = []
    for t in range(T):
        obs = {"joint_positions": ep.joint_positions[t], "joint_torques": ep.joint_torques[t]}
        obs.update({f"image_{c}": ep.images[c][t] for c in es.cameras})
        obs.update({f"tactile_{f}": ep.tactile[f][t] for f in es.tactile})
        obs.update({f"depth_{c}": ep.depth[c][t][..., None] for c in es.depth})
        steps.append({"observation": obs, "action": ep.actions[t], "reward": reward[t], "discount": np.float32(1.0),
                      "is_first": t == 0, "is_last": t == T - 1, "is_terminal": t == T - 1,
                      "language_instruction": instruction, "timestamp": float(ep.timestamps[t])})
    meta = {"file_path": str(ep.path), "hand": str(m.get("hand", es.bounds.hand)),
            "grasp_type": int(m.get("grasp_type", -1)), "grasp_name": str(m.get("grasp_name", "")),
            "object_id": str(m.get("object_id", "")), "object_category": str(m.get("object_category", "")),
            "operator_id": str(m.get("operator_id", "")), "source": str(m.get("source", "")),
            "success": success, "practice": bool(m.get("practice", False)),
            "metadata_json": json.dumps(m, default=str)}
    return {"steps": steps, "episode_metadata": meta}


def export_rlds(episodes_dir: str | Path, out: str | Path, *, name: str = DATASET_NAME, version: str = VERSION,
                overwrite: bool = False, progress: ProgressFn | None = None) -> Path:
    """Export an episode directory as an RLDS dataset in TFDS format.

    Args:
        episodes_dir: directory of episode HDF5 files with their ``normalization.json``.
        out: the TFDS data directory to create; the dataset lands in ``out/<name>/<version>``.
        name: the TFDS dataset name.
        version: its version (``x.y.z``).
        overwrite: replace an existing ``out`` once the new export is complete.
        progress: called with 1 after each episode.

    Returns:
        The dataset directory ``out/<name>/<version>`` (pass it to ``tfds.builder_from_directory``).
    """
    import tensorflow_datasets as tfds  # noqa: PLC0415  (optional extra)

    es = open_episode_set(episodes_dir)
    features = rlds_features(es.dof, es.cameras, es.tactile, es.depth)

    def examples(first: int, end: int):
        for i in range(first, end):
            ep = es.read(i)
            yield f"{i:06d}-{ep.path.stem}", _example(ep, es)
            if progress:
                progress(1)

    tfds.disable_progress_bar()  # the CLI shows its own progress
    out = Path(out)
    with staged_output(out, overwrite=overwrite) as stage:
        builder = tfds.dataset_builders.store_as_tfds_dataset(
            name=name, version=version, features=features, split_datasets={k: examples(a, b) for k, (a, b) in es.split_ranges().items()},
            data_dir=stage, file_format="tfrecord", disable_shuffling=True,
            description=(f"dexfactory {es.bounds.hand} episodes from {Path(episodes_dir).resolve()}: RLDS with a "
                         f"{es.dof}-DoF joint-position action, {es.fps} Hz. Joint values normalised to [-1, 1] by "
                         f"{SIDECAR_NAME} (copied beside the shards)."),
        )
        ds_dir = Path(builder.data_dir)
        shutil.copy2(es.directory / SIDECAR_NAME, ds_dir / SIDECAR_NAME)
        (ds_dir / "dexfactory.json").write_text(json.dumps({"fps": es.fps, "hand": es.bounds.hand,
                                                            "normalization": es.bounds.to_json()}, indent=2))
        shutil.rmtree(stage / "downloads", ignore_errors=True)  # TFDS's empty download cache
        rel = ds_dir.relative_to(stage)
    return out / rel
