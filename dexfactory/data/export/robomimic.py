"""robomimic HDF5: one file holding every episode as ``data/demo_N`` (robomimic's documented layout)::

    data                       attrs: total (frames), env_args (JSON: env_name, type, env_kwargs)
      demo_N                   attrs: num_samples, source_file, metadata (JSON)
        obs/joint_positions    (T, dof) f32, normalised to [-1, 1]
        obs/joint_torques      (T, dof) f32
        obs/<camera>_image     (T, H, W, 3) uint8
        obs/tactile_<finger>   (T, h, w, 1) uint8 (robomimic's depth modality: HWC)
        obs/<camera>_depth     (T, H, W, 1) uint16 mm (when the episodes have depth)
        next_obs/...           the same keys, one step ahead (the last step repeated)
        actions                (T, dof) f32 target joint positions, normalised
        rewards                (T,) f32: 1 on the last step of a successful episode
        dones                  (T,) int64: 1 on the last step
    mask/train, mask/valid     demo names: the directory's splits.json (``dexfactory split``; its val is
                               robomimic's valid, test kept as mask/test), else a seeded 90/10 split;
                               mask/sim, mask/real by source

``env_args.type`` is robomimic's ``EnvType.GYM_TYPE`` (2): there is no robosuite environment to
replay these in; ``env_kwargs`` carries the hand, joint names, normalisation bounds and fps. Read it
back with ``robomimic.utils.dataset.SequenceDataset``.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from dexfactory.data.export.common import ProgressFn, open_episode_set, staged_output, task_text

FILE_NAME = "dataset.hdf5"
GYM_ENV_TYPE = 2  # robomimic.envs.env_base.EnvType.GYM_TYPE
VALID_FRACTION = 0.1


def obs_keys(cameras, tactile, depth=()) -> dict[str, list[str]]:
    """robomimic observation keys by modality (``low_dim``; ``rgb``; ``depth`` for depth and tactile maps)."""
    return {"low_dim": ["joint_positions", "joint_torques"], "rgb": [f"{c}_image" for c in cameras],
            "depth": [f"{c}_depth" for c in depth] + [f"tactile_{f}" for f in tactile]}


def export_robomimic(episodes_dir: str | Path, out: str | Path, *, seed: int = 0, overwrite: bool = False,
                     progress: ProgressFn | None = None) -> Path:
    """Export an episode directory as one robomimic HDF5 file.

    Args:
        episodes_dir: directory of episode HDF5 files with their ``normalization.json``.
        out: the directory to create; the file is ``out/dataset.hdf5``.
        seed: seed of the 90/10 train/valid split used when the directory has no ``splits.json``.
        overwrite: replace an existing ``out`` once the new export is complete.
        progress: called with 1 after each episode.

    Returns:
        The HDF5 file's path.
    """
    es = open_episode_set(episodes_dir)
    n = len(es.paths)
    names = [f"demo_{i}" for i in range(n)]
    if es.splits is not None:  # the directory's splits.json; robomimic names the validation split "valid"
        split_masks = {s: [names[i] for i in range(n) if es.splits[i] == s] for s in dict.fromkeys(es.splits)}
        split_masks = {("valid" if k == "val" else k): v for k, v in split_masks.items()}
    else:
        n_valid = max(int(round(VALID_FRACTION * n)), 1) if n >= 2 else 0
        valid = set(np.random.default_rng(seed).permutation(n)[:n_valid].tolist())
        split_masks = {"train": [d for i, d in enumerate(names) if i not in valid],
                       "valid": [d for i, d in enumerate(names) if i in valid]}
    sources: dict[str, list[str]] = {}
    out = Path(out)
    with staged_output(out, overwrite=overwrite) as stage:
        with h5py.File(stage / FILE_NAME, "w") as f:
            data = f.create_group("data")
            total = 0
            for i, ep in enumerate(es):
                T = len(ep.timestamps)
                g = data.create_group(names[i])
                obs = {"joint_positions": ep.joint_positions, "joint_torques": ep.joint_torques}
                obs.update({f"{c}_image": ep.images[c] for c in es.cameras})
                obs.update({f"tactile_{k}": ep.tactile[k][..., None] for k in es.tactile})
                obs.update({f"{c}_depth": ep.depth[c][..., None] for c in es.depth})  # (T, h, w, 1): robomimic depth maps are HWC
                for key, arr in obs.items():
                    nxt = np.concatenate([arr[1:], arr[-1:]], axis=0)
                    big = arr.ndim >= 3
                    kw = {"compression": "gzip", "compression_opts": 1, "chunks": (1,) + arr.shape[1:]} if big else {}
                    g.create_dataset(f"obs/{key}", data=arr, **kw)
                    g.create_dataset(f"next_obs/{key}", data=nxt, **kw)
                g.create_dataset("actions", data=np.asarray(ep.actions, np.float32))
                rewards = np.zeros(T, np.float32)
                rewards[-1] = float(bool(ep.metadata.get("success", False)))
                dones = np.zeros(T, np.int64)
                dones[-1] = 1
                g.create_dataset("rewards", data=rewards)
                g.create_dataset("dones", data=dones)
                g.attrs["num_samples"] = T
                g.attrs["source_file"] = ep.path.name
                g.attrs["task"] = task_text(ep.metadata)
                g.attrs["metadata"] = json.dumps(ep.metadata, default=str)
                sources.setdefault(str(ep.metadata.get("source", "unknown")), []).append(names[i])
                total += T
                if progress:
                    progress(1)
            data.attrs["total"] = total
            data.attrs["env_args"] = json.dumps({
                "env_name": f"dexfactory-{es.bounds.hand}", "type": GYM_ENV_TYPE,
                "env_kwargs": {"hand": es.bounds.hand, "fps": es.fps, "joint_names": list(es.bounds.joint_names),
                               "normalization": es.bounds.to_json(), "obs_keys": obs_keys(es.cameras, es.tactile, es.depth),
                               "source_dir": str(Path(episodes_dir).resolve())},
            })
            masks = {**split_masks, **sources}
            for key, demos in masks.items():
                f.create_dataset(f"mask/{key}", data=np.array(demos, dtype="S"))
    return out / FILE_NAME
