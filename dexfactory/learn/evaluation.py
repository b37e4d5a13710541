"""Generate grasps from a trained run and evaluate them: six-direction success, diversity and
type accuracy per Feix type.

Type accuracy asks whether a grasp generated as type t looks like type t: its grasp joints'
nearest template (in the hand's normalised joint space) among the hand's shipped templates of
the run's types (``scenes/templates/<hand>/``) must be of type t. The same check on the training
data itself gives the ceiling a generator can reach.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from dexfactory.errors import ConfigError
from dexfactory.learn.dataset import decode_outputs, object_points
from dexfactory.learn.model import sample
from dexfactory.learn.trainer import atomic_write_json, restore_run_params
from dexfactory.real.profiles import station_hardware


class Generator:
    """A trained run, ready to generate grasps (in the object frame) for any object.

    Args:
      run_dir: a directory written by :func:`dexfactory.learn.trainer.train`.
    """

    def __init__(self, run_dir: str | Path):
        from dexfactory.compile_cache import enable_compile_cache
        from dexfactory.scene.hands import load_hand

        enable_compile_cache()  # the sampler of a model evaluated before is loaded, not compiled
        loaded = restore_run_params(run_dir)
        self.run_dir = Path(run_dir)
        self.params, self.model, self.record, self.step = loaded["params"], loaded["model"], loaded["record"], loaded["step"]
        self.hand = load_hand(self.record["hand"])
        self.types: list[int] = list(self.record["types"])
        self.conditioned: bool = bool(self.record["model"]["type_conditioning"])
        cfg = self.model.cfg
        self._sample = jax.jit(partial(sample, self.model, steps=cfg.flow_steps))

    def sample(self, obj, grasp_type: int, n: int, *, scale: float = 1.0, seed: int = 0):
        """``n`` grasps of Feix type ``grasp_type`` on ``obj`` (an ``ObjectAsset``) at ``scale``.

        Returns:
          :class:`dexfactory.validate.Grasps` (a type-blind run ignores ``grasp_type``).
        """
        from dexfactory.validate import Grasps

        points = jnp.asarray(object_points([obj], self.model.cfg.points, int(self.record["train"]["seed"])))
        tid = int(grasp_type) if self.conditioned else 0
        key = jax.random.fold_in(jax.random.key(seed), int(grasp_type))
        pose, joints = self._sample(self.params, points, jnp.zeros(n, jnp.int32), jnp.full(n, scale, jnp.float32),
                                    jnp.full(n, tid, jnp.int32), key)
        out = decode_outputs(np.asarray(pose), np.asarray(joints), self.hand)
        return Grasps(object_scale=np.full(n, scale), **out)


class TemplateClassifier:
    """Nearest-template grasp-type check on grasp joints, among the hand's shipped templates of ``types``."""

    def __init__(self, hand, types):
        from dexfactory.synth.templates import load_templates

        tpls = load_templates(hand, [int(t) for t in types], generations=0)
        missing = sorted(set(int(t) for t in types) - {t.feix_id for t in tpls})
        if missing:
            raise ConfigError(f"scenes/templates/{hand.name}/: no template for types {missing}; the type check needs one per type")
        self.hand = hand
        self.type_ids = np.array([t.feix_id for t in tpls])
        self.q = hand.normalize(np.array([t.q for t in tpls]))

    def predict(self, grasp_q: np.ndarray) -> np.ndarray:
        """Feix id of each grasp's nearest template, (N, dof) -> (N,)."""
        d = np.linalg.norm(self.hand.normalize(grasp_q)[:, None, :] - self.q[None], axis=-1)
        return self.type_ids[np.argmin(d, axis=1)]

    def accuracy(self, grasp_q: np.ndarray, grasp_type) -> float:
        """Fraction of grasps whose nearest template has their type."""
        return float(np.mean(self.predict(grasp_q) == np.asarray(grasp_type))) if len(grasp_q) else float("nan")


def diversity(grasps) -> dict[str, float]:
    """Mean pairwise distance between grasps: root position (mm), root rotation (deg), grasp
    joints (rad, RMS over joints)."""
    from dexfactory.scene.frames import angle_between_deg

    n = len(grasps)
    if n < 2:
        return {"pos_mm": 0.0, "rot_deg": 0.0, "q_rad": 0.0}
    i, j = np.triu_indices(n, 1)
    pos = np.linalg.norm(grasps.root_pos[i] - grasps.root_pos[j], axis=1).mean() * 1000.0
    rot = np.mean(angle_between_deg(grasps.root_quat[i], grasps.root_quat[j]))
    q = np.sqrt(np.mean((grasps.grasp_q[i] - grasps.grasp_q[j]) ** 2, axis=1)).mean()
    return {"pos_mm": float(pos), "rot_deg": float(rot), "q_rad": float(q)}


@dataclass
class EvalReport:
    run: str
    objects: list[str]
    per_type: dict[int, dict] = field(default_factory=dict)
    overall: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        return {"run": self.run, "objects": self.objects, "settings": self.settings, "overall": self.overall,
                "per_type": {str(k): v for k, v in self.per_type.items()}}


def resolve_objects(spec: str | None, record: dict):
    """Objects to evaluate on: ``None``/``"heldout"`` (the run's held-out objects), ``"train"``,
    comma-separated ids of the run's object set, or an object set name/path (all its objects)."""
    from dexfactory.scene.objects import get_object, load_object_set

    if spec in (None, "heldout", "holdout"):
        ids = record["holdout_objects"]
        if not ids:
            raise ConfigError(f"{record['data']}: the run held no objects out (train.holdout_objects); pass --objects")
        return [get_object(i, set=record["object_set"]) for i in ids]
    if spec == "train":
        return [get_object(i, set=record["object_set"]) for i in record["train_objects"]]
    if "," in spec or not (Path(spec).exists() or _is_set_name(spec)):
        return [get_object(i.strip(), set=record["object_set"]) for i in spec.split(",") if i.strip()]
    return load_object_set(spec)


def _is_set_name(name: str) -> bool:
    from dexfactory.scene.objects import list_object_sets

    return name in list_object_sets()


def station_success(station, obj, grasps, grasp_type: int, *, scale: float, tag: str) -> np.ndarray:
    """Replay generated grasps on the sim stand-in (a ``dexfactory.mix.transfer.Station``) as
    transfer trials: did each hold in all six directions under its reality profile? (N,) bool."""
    from dexfactory.mix.transfer import TrialGrasp  # noqa: PLC0415

    ok = np.zeros(len(grasps), bool)
    for i in range(len(grasps)):
        g = TrialGrasp(trial_id=f"{tag}-{i}", hand=station.hand.name, object_id=obj.id, object_category=obj.category,
                       object_scale=float(scale), grasp_type=int(grasp_type), root_pos=grasps.root_pos[i],
                       root_quat=grasps.root_quat[i], pregrasp_q=grasps.pregrasp_q[i], grasp_q=grasps.grasp_q[i],
                       squeeze_q=grasps.squeeze_q[i], sim_success=False, sim_soft=0.0, source="generated")
        ok[i] = bool(station.trial(g, None)["real_success"])
    return ok


def evaluate(generator: Generator | str | Path, objects=None, *, per_type: int = 8, types=None, validate: bool = True,
             engine="cpu", replicas: int = 0, randomization: str = "default", scale: float = 1.0, seed: int = 0,
             reality: str | None = None, on_object=None) -> EvalReport:
    """Generate ``per_type`` grasps of each type on each object and score them per type.

    Args:
      generator: a :class:`Generator` or a run directory.
      objects: ``ObjectAsset`` list, or a spec for :func:`resolve_objects` (default held-out).
      types: Feix ids to generate (default the run's).
      validate: run the six-direction test (``engine``, ``replicas`` randomised replicas).
      reality: also replay every grasp on the sim stand-in under this reality profile
        (``real_finetune/reality/``, e.g. ``default``) as a transfer trial: the sim-to-real check.
      on_object: called with (object id, done, total) after each object.

    Returns:
      An :class:`EvalReport`: per type ``generated``, ``success`` (nominal six-direction pass
      rate, the GSR analogue; None without ``validate``), ``soft_success``, ``real_success``
      (held on the stand-in; None without ``reality``), ``type_accuracy`` and ``diversity``;
      ``overall`` averages over all generated grasps.
    """
    from dexfactory.taxonomy import grasp_type as feix
    from dexfactory.validate import disturbance_test

    gen = generator if isinstance(generator, Generator) else Generator(generator)
    objs = objects if isinstance(objects, list) else resolve_objects(objects, gen.record)
    types = [int(t) for t in (types or gen.types)]
    clf = TemplateClassifier(gen.hand, gen.types)
    rows: dict[int, dict[str, list]] = {t: {"pred": [], "ok": [], "soft": [], "div": [], "real": []} for t in types}
    backend = station = None
    if validate:
        from dexfactory.sim import make_backend

        backend = make_backend(engine) if isinstance(engine, str) else engine
    if reality is not None:
        from dexfactory.mix.transfer import Station  # noqa: PLC0415

        station = Station(station_hardware(gen.hand.name), reality)
    cache: dict = {}
    for k, obj in enumerate(objs):
        for t in types:
            g = gen.sample(obj, t, per_type, scale=scale, seed=seed + 1000 * k)
            rows[t]["pred"].append(clf.predict(g.grasp_q))
            rows[t]["div"].append(diversity(g))
            if validate:
                res = disturbance_test(gen.hand, obj, g, engine=backend, replicas=replicas, randomization=randomization,
                                       seed=seed + k, scene_cache=cache)
                rows[t]["ok"].append(res.success)
                rows[t]["soft"].append(res.soft_success)
            if station is not None:
                rows[t]["real"].append(station_success(station, obj, g, t, scale=scale, tag=f"{obj.id}-{t}"))
        cache.clear()
        if station is not None:
            station.close()  # one object's rigs at a time
        if on_object:
            on_object(obj.id, k + 1, len(objs))
    report = EvalReport(run=str(gen.run_dir), objects=[o.id for o in objs],
                        settings={"per_type": per_type, "validate": validate, "engine": getattr(backend, "name", None),
                                  "replicas": replicas, "scale": scale, "seed": seed, "conditioned": gen.conditioned,
                                  "step": gen.step, "reality": None if station is None else station.reality.name,
                                  "station": None if station is None else f"sim:{station.profile.name}"})
    all_pred, all_true, all_ok, all_real = [], [], [], []
    for t in types:
        pred = np.concatenate(rows[t]["pred"])
        ok = np.concatenate(rows[t]["ok"]) if validate else None
        divs = rows[t]["div"]
        report.per_type[t] = {
            "name": feix(t).name, "generated": int(len(pred)),
            "success": float(ok.mean()) if validate else None,
            "soft_success": float(np.concatenate(rows[t]["soft"]).mean()) if validate and replicas else None,
            "real_success": float(np.concatenate(rows[t]["real"]).mean()) if station is not None else None,
            "type_accuracy": float(np.mean(pred == t)),
            "diversity": {k: float(np.mean([d[k] for d in divs])) for k in divs[0]},
        }
        all_pred.append(pred)
        all_true.append(np.full(len(pred), t))
        if validate:
            all_ok.append(ok)
        if station is not None:
            all_real.append(np.concatenate(rows[t]["real"]))
    report.overall = {"generated": int(sum(len(p) for p in all_pred)),
                      "type_accuracy": float(np.mean(np.concatenate(all_pred) == np.concatenate(all_true))),
                      "success": float(np.concatenate(all_ok).mean()) if validate else None,
                      "real_success": float(np.concatenate(all_real).mean()) if station is not None else None}
    return report


def write_report(report: EvalReport, path: str | Path) -> Path:
    """The report as JSON (atomically)."""
    path = Path(path)
    atomic_write_json(path, report.to_json())
    return path


def data_type_accuracy(gs, hand) -> float:
    """The template check on training rows themselves: the ceiling for a generator's type accuracy."""
    return TemplateClassifier(hand, gs.types).accuracy(gs.grasp_q, gs.grasp_type)


__all__ = ["EvalReport", "Generator", "TemplateClassifier", "data_type_accuracy", "diversity", "evaluate",
           "resolve_objects", "station_hardware", "station_success", "write_report"]
