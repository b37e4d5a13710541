"""The six-direction disturbance test, the engines' canonical workload (DESIGN.md protocol).

Per grasp: the hand (mocap-rooted, placed at the grasp's root pose in the object frame) starts
at ``pregrasp_q``, ramps to ``grasp_q`` (0.4 s) and ``squeeze_q`` (0.4 s) with gravity off; then
a constant 1 N force pushes the object's centre of mass along +x, -x, +y, -y, +z, -z for 2 s
each, checked every 0.2 s. Success: translation < 5 cm and rotation < 15° at every check in all
six directions. The approach runs once per world and the six pushes fork from its end state,
which is the same experiment as re-running the approach six times (the approach is
deterministic) at a quarter of the cost. A push world that has failed, or settled for good,
stops (:class:`PushChecks`, the checks as a loop rule run inside the engine call): engines
where a new batch size is cheap (cpu, MJX-Warp) run ``checks_per_call`` checks a call and drop
stopped worlds between calls; MJX-JAX, which compiles for minutes per size, runs the whole
push in one call with stopped worlds idle.
Displacements are measured from the object's initial pose, so a squeeze that shoves the object
away also fails.

Worlds per grasp: one at the nominal protocol physics (its result is ``success``, comparable to
Dexonomy / DexGraspBench), plus ``replicas`` randomised worlds (``soft_success`` is the fraction
of them that pass) when the randomisation preset varies anything.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from dexfactory.data.record import Grasps  # the record's pose arrays; re-exported here for callers
from dexfactory.randomize import RandomizationPreset, WorldParams, draw, load_preset, nominal
from dexfactory.protocol import ValidationProtocol, within_limits
from dexfactory.scene.assemble import Scene, assemble
from dexfactory.scene.frames import angle_between_deg, quat_angle_deg
from dexfactory.scene.layout import find_set
from dexfactory.sim import Backend, Loop, Phase, Schedule, State, make_backend

DIRECTIONS = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=float)
DIRECTION_NAMES = ("+x", "-x", "+y", "-y", "+z", "-z")


@dataclass
class ValidationResult:
    success: np.ndarray  # (N,) bool, nominal physics
    soft_success: np.ndarray  # (N,) float in [0, 1] over the randomised replicas
    disp: np.ndarray  # (N, 6) max translation (m) per push direction, nominal world
    rot_deg: np.ndarray  # (N, 6) max rotation (deg) per push direction, nominal world
    replica_success: np.ndarray  # (N, K) bool
    params: dict[str, np.ndarray]  # randomised draws, each (N, K)
    engine: str = "cpu"
    steps: int = 0  # physics steps executed over all worlds
    seconds: float = 0.0
    info: dict = field(default_factory=dict)


@dataclass(frozen=True)
class PushChecks:
    """The pushes' checks as a :class:`~dexfactory.sim.LoopRule`: one formula (numpy on the cpu
    engine, JAX inside the mjx engine's compiled loop), so any number of checks runs as one
    engine call and the push state stays on the device between them.

    Each loop block is one check interval of the push. Before block ``k > 0`` the rule checks
    the state block ``k - 1`` ended in (check ``first + k - 1`` of the push); the caller checks
    the loop's final state with :meth:`check` itself. A check updates the world's maxima
    (translation, rotation from the object's initial pose) while it is live; with early stop
    it stops a world that failed, and one that has settled for good (``settle_stop``: still for
    ``settle_checks`` checks in a row, with margin to the limits for the time left). A stopped
    world's push force is off; its maxima stay where it stopped. Labels are the full test's.

    Attributes:
      qpos_adr, dof_adr: the object's free joint in qpos and qvel; body: its body; nbody: bodies.
      hand_dof_adr: the hand joints' dof addresses (a moving finger is not settled).
      n_checks: checks per push; interval: seconds between checks.
      max_translation, max_rotation_deg: the limits.
      stop_failed: early stop (a failed world stops); settle: settle stop on as well.
      settle_speed, settle_spin_deg, settle_joint_speed, settle_checks: ``ValidationProtocol``'s.
    """

    qpos_adr: int
    dof_adr: int
    body: int
    nbody: int
    hand_dof_adr: tuple
    n_checks: int
    interval: float
    max_translation: float
    max_rotation_deg: float
    stop_failed: bool
    settle: bool
    settle_speed: float
    settle_spin_deg: float
    settle_joint_speed: float
    settle_checks: int

    reads = ("qpos", "qvel")
    writes = ("xfrc",)

    @classmethod
    def of(cls, scene: Scene, protocol: ValidationProtocol) -> "PushChecks":
        """The checks of ``protocol`` on ``scene``.

        Args:
          scene: the validation scene (free object).
          protocol: the test's numbers.

        Returns:
          The rule.
        """
        p = protocol
        return cls(qpos_adr=int(scene.object_qpos_adr), dof_adr=int(scene.object_dof_adr), body=int(scene.object_body),
                   nbody=int(scene.model.nbody), hand_dof_adr=tuple(map(int, scene.hand_dof_adr)),
                   n_checks=p.push_steps // p.check_every, interval=p.check_every * scene.model.opt.timestep,
                   max_translation=p.max_translation, max_rotation_deg=p.max_rotation_deg,
                   stop_failed=p.early_stop, settle=p.early_stop and p.settle_stop, settle_speed=p.settle_speed,
                   settle_spin_deg=p.settle_spin_deg, settle_joint_speed=p.settle_joint_speed,
                   settle_checks=p.settle_checks)

    def start(self, state: State) -> dict[str, np.ndarray]:
        """The carry of push worlds starting from ``state`` (nothing measured yet, all live).

        Args:
          state: the push worlds' start (the approach's end).

        Returns:
          Per-world arrays: ``max_disp``, ``max_rot``, ``live``, and the settle watch's
          ``pose`` / ``travel`` / ``count``.
        """
        w, a = state.n_worlds, self.qpos_adr
        return {"max_disp": np.zeros(w), "max_rot": np.zeros(w), "live": np.ones(w, dtype=bool),
                "pose": state.qpos[:, a : a + 7].copy(), "travel": np.full(w, np.inf), "count": np.zeros(w, dtype=int)}

    def check(self, xp, c, qpos, qvel, carry: dict) -> dict:
        """The carry after check ``c`` (0-based; an int or (W,)) of worlds now at ``qpos``/``qvel``.

        Args:
          xp: ``numpy`` or ``jax.numpy``.
          c: the check's index in the push.
          qpos: (W, nq); qvel: (W, nv).
          carry: as :meth:`start` gives it.

        Returns:
          The new carry.
        """
        a, v = self.qpos_adr, self.dof_adr
        pose = qpos[:, a : a + 7]
        finite = xp.isfinite(qpos).all(axis=1) & xp.isfinite(qvel).all(axis=1)
        disp = xp.where(finite, xp.linalg.norm(pose[:, :3], axis=1), xp.inf)
        rot = xp.where(finite, quat_angle_deg(pose[:, 3:], xp), xp.inf)
        live = carry["live"]
        out = dict(carry)
        out["max_disp"] = xp.where(live, xp.maximum(carry["max_disp"], disp), carry["max_disp"])
        out["max_rot"] = xp.where(live, xp.maximum(carry["max_rot"], rot), carry["max_rot"])
        if self.stop_failed:
            live = live & within_limits(disp, rot, self.max_translation, self.max_rotation_deg)
        if self.settle:
            remaining_s = (self.n_checks - 1 - c) * self.interval
            travel = xp.linalg.norm(pose[:, :3] - carry["pose"][:, :3], axis=1)
            turned = angle_between_deg(carry["pose"][:, 3:], pose[:, 3:], xp)
            speed = xp.linalg.norm(qvel[:, v : v + 3], axis=1)
            spin = xp.degrees(xp.linalg.norm(qvel[:, v + 3 : v + 6], axis=1))
            joints = xp.abs(qvel[:, list(self.hand_dof_adr)]).max(axis=1)
            still = ((travel < self.settle_speed * self.interval) & (speed < self.settle_speed)
                     & (turned < self.settle_spin_deg * self.interval) & (spin < self.settle_spin_deg)
                     & (joints < self.settle_joint_speed)
                     & (travel <= carry["travel"] * (1.0 + 1e-3) + 1e-7)  # creep not speeding up
                     # creeping at these rates to the end of the push would still hold
                     & within_limits(out["max_disp"] + remaining_s * self.settle_speed,
                                     out["max_rot"] + remaining_s * self.settle_spin_deg,
                                     self.max_translation, self.max_rotation_deg))
            out["count"] = xp.where(still, carry["count"] + 1, 0)
            out["pose"], out["travel"] = pose, travel
            live = live & (out["count"] < self.settle_checks)
        out["live"] = live
        return out

    def __call__(self, xp, k, data, inputs, carry):
        checked = self.check(xp, inputs["first"] + k - 1, data["qpos"], data["qvel"], carry)
        carry = {n: xp.where(k > 0, checked[n], carry[n]) for n in carry}  # block 0: nothing to check yet
        force = inputs["force"] * carry["live"][:, None]
        on_object = (np.arange(self.nbody) == self.body)[None, :, None]
        return {"xfrc": xp.concatenate([force, 0.0 * force], axis=-1)[:, None, :] * on_object}, carry


def _scene_for(hand, obj, scale: float, protocol: ValidationProtocol, cache: dict) -> Scene:
    key = (getattr(hand, "name", id(hand)), obj.id, round(float(scale), 6), protocol.hard)
    if key not in cache:
        cache[key] = assemble(hand, obj, scale=scale, physics=protocol.effective_physics())
    return cache[key]


def _resolve_preset(randomization) -> RandomizationPreset:
    if isinstance(randomization, RandomizationPreset):
        return randomization
    return load_preset(randomization)


def _varies(preset: RandomizationPreset) -> bool:
    return any(getattr(preset, f) is not None for f in ("friction", "object_mass", "actuator_gain", "joint_damping"))


def run_disturbance(
    scene: Scene,
    grasps: Grasps,
    params: WorldParams,
    backend: Backend,
    protocol: ValidationProtocol,
    label_only: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Run the test for ``len(params)`` worlds (world i = grasp ``i``'s row in ``grasps``).

    Returns the per-world, per-direction max translation (W, 6) and rotation (W, 6), and the
    physics steps executed. Worlds whose physics diverged get infinite displacement.
    ``label_only`` (W,) marks worlds of which only the pass/fail label is used (randomised
    replicas): with early stop, once one of their pushes fails the other five stop where they
    are, so their maxima are partial but their label is the full test's.

    Args:
      scene: the validation scene (free object, at the grasps' scale).
      grasps: one row per world.
      params: per-world physics (W rows).
      backend: the engine (its declared ``cheap_resize`` / ``compact_below`` steer early stop).
      protocol: the test's numbers.
      label_only: (W,) bool, worlds whose label alone is kept.

    Returns:
      ``(max_translation (W, 6) m, max_rotation (W, 6) deg, physics steps)``.
    """
    w = len(grasps)
    qpos = scene.initial_qpos(grasps.pregrasp_q, root_pos=grasps.root_pos, root_quat=grasps.root_quat)
    state = State.initial(
        scene.model,
        qpos,
        ctrl=grasps.pregrasp_q,
        mocap_pos=grasps.root_pos[:, None, :],
        mocap_quat=grasps.root_quat[:, None, :],
    )
    approach = Schedule(
        (
            Phase("grasp", protocol.grasp_steps, ctrl=grasps.grasp_q),
            Phase("squeeze", protocol.squeeze_steps, ctrl=grasps.squeeze_q),
        )
    )
    r = backend.run(scene, approach, state, params)
    steps = w * approach.total_steps
    bad_approach = r.diverged.copy()

    # Fork: world i, direction j -> row 6 i + j.
    pushed = r.final.repeat(6)
    push_params = params.take(np.repeat(np.arange(w), 6))
    forces = np.tile(DIRECTIONS, (w, 1)) * (protocol.push_accel * push_params.object_mass)[:, None]
    rule = PushChecks.of(scene, protocol)
    carry = rule.start(pushed)  # every push world's; the batch runs rows ``running`` of it
    bad = np.repeat(bad_approach, 6)
    carry["max_disp"][bad], carry["live"][bad] = np.inf, False
    # Engines that resize cheaply run a few checks a call and drop stopped worlds between calls;
    # the others run the whole push in one call, stopped worlds idle (their force off).
    resize = protocol.early_stop and backend.cheap_resize
    per_call = max(1, int(backend.checks_per_call)) if resize else rule.n_checks
    stop_with_sibling = np.zeros(w, dtype=bool) if label_only is None else np.asarray(label_only, bool)
    world = np.arange(6 * w) // 6
    running = np.flatnonzero(~bad)
    current = pushed.take(running)
    c = 0
    while c < rule.n_checks and carry["live"][running].any():
        calls = min(per_call, rule.n_checks - c)
        loop = Loop("push", calls, protocol.check_every, rule,
                    inputs={"force": forces[running], "first": np.full(running.size, c)},
                    carry={k: v[running] for k, v in carry.items()})
        rr = backend.run(scene, Schedule((loop,)), current, push_params.take(running))
        steps += running.size * calls * protocol.check_every
        out = rule.check(np, c + calls - 1, rr.final.qpos, rr.final.qvel, rr.carry)
        lost = rr.diverged & rr.carry["live"]  # diverged while live: a fail; a world stopped before keeps its label
        out["max_disp"][lost], out["live"][lost] = np.inf, False
        for k, v in out.items():
            carry[k][running] = v
        c += calls
        if stop_with_sibling.any():
            # A randomised replica is decided by its first failed push: its siblings stop too.
            failed = ~protocol.holds(carry["max_disp"], carry["max_rot"])
            decided = np.zeros(w, dtype=bool)
            decided[world[failed]] = True
            carry["live"] &= ~(decided & stop_with_sibling)[world]
        live = carry["live"][running]
        current = rr.final
        if not resize:
            continue
        if live.sum() < backend.compact_below * running.size:
            keep = np.flatnonzero(live)
            current, running = current.take(keep), running[keep]
        elif live.any() and not live.all():
            # Stopped worlds stay only to keep the batch size: they take over a live world's
            # state and push, so a flung or diverged object cannot hold the solver at its
            # iteration limit for the whole batch. (Only live rows are ever read.)
            filler = np.where(live, np.arange(running.size), np.flatnonzero(live)[0])
            current, running = current.take(filler), running[filler]
    max_disp, max_rot = carry["max_disp"], carry["max_rot"]
    return max_disp.reshape(w, 6), max_rot.reshape(w, 6), steps


def disturbance_test(
    hand,
    obj,
    grasps: Grasps,
    *,
    engine: str | Backend = "cpu",
    replicas: int = 4,
    randomization="none",
    protocol: ValidationProtocol | None = None,
    seed: int = 0,
    scene_cache: dict | None = None,
) -> ValidationResult:
    """Validate ``grasps`` of ``hand`` on ``obj`` with the six-direction test.

    ``engine`` is ``"cpu"``, ``"mjx"`` or a backend from ``dexfactory.sim.make_backend``.
    ``randomization`` is a preset name/path/object; its ``object_scale`` range is ignored here
    (each grasp carries its own scale).

    Args:
      hand: the ``Hand``.
      obj: the ``ObjectAsset``.
      grasps: N grasps in the object frame.
      engine: an engine name or a :class:`dexfactory.sim.Backend`.
      replicas: K randomised worlds per grasp (0 when the preset varies nothing).
      randomization: a preset name, path or ``RandomizationPreset``.
      protocol: the test's numbers (default ``ValidationProtocol()``).
      seed: seed of the randomised draws.
      scene_cache: dict reused across calls for the assembled scenes.

    Returns:
      A :class:`ValidationResult`.
    """
    return disturbance_test_many(hand, [(obj, grasps)], engine=engine, replicas=replicas,
                                 randomization=randomization, protocol=protocol, seeds=[seed],
                                 scene_cache=scene_cache)[0]


def disturbance_test_many(
    hand,
    items,
    *,
    engine: str | Backend = "cpu",
    replicas: int = 4,
    randomization="none",
    protocol: ValidationProtocol | None = None,
    seeds,
    scene_cache: dict | None = None,
    scene_sets=None,
) -> list[ValidationResult]:
    """Validate several (object, grasps) items, with as few engine batches as the scenes allow.

    Each item's result is what :func:`disturbance_test` gives it alone with its seed (its
    randomised draws are its own; worlds do not interact). Without ``scene_sets`` every
    (object, scale) runs as its own batch; with them, all worlds whose (object, scale) is a
    member of one :class:`~dexfactory.scene.layout.SceneSet` run as one batch on the set's
    model, each world holding its member (``WorldParams.object_member``): one device model
    and one compile for many objects on a GPU engine.

    Args:
      hand: the ``Hand``.
      items: ``[(ObjectAsset, Grasps)]``.
      engine: an engine name or a :class:`dexfactory.sim.Backend`.
      replicas: K randomised worlds per grasp (0 when the preset varies nothing).
      randomization: a preset name, path or ``RandomizationPreset``.
      protocol: the test's numbers (default ``ValidationProtocol()``).
      seeds: one seed of the randomised draws per item.
      scene_cache: dict reused across calls for the assembled plain scenes.
      scene_sets: free-object scene sets covering the items' (object, scale) pairs, or None.

    Returns:
      One :class:`ValidationResult` per item, in order.
    """
    import time

    t0 = time.perf_counter()
    protocol = protocol or ValidationProtocol()
    backend = make_backend(engine) if isinstance(engine, str) else engine
    preset = _resolve_preset(randomization)
    k = replicas if _varies(preset) else 0
    cache = {} if scene_cache is None else scene_cache
    f0 = protocol.effective_physics().friction[0]
    m0 = protocol.physics.object_mass

    # Per item: its draws (exactly those of a lone disturbance_test with its seed) and outputs.
    outs = []
    for (obj, grasps), seed in zip(items, seeds, strict=True):
        n = len(grasps)
        drawn = draw(preset, n * k, np.random.default_rng(seed), friction=f0, object_mass=m0) if k else None
        if drawn is not None and protocol.hard:
            drawn = WorldParams(**(drawn.as_dict() | {"friction": drawn.friction * 0.5}))
        outs.append({"n": n, "drawn": drawn, "success": np.zeros(n, dtype=bool), "disp": np.zeros((n, 6)),
                     "rot": np.zeros((n, 6)), "rep": np.zeros((n, k), dtype=bool), "steps": 0})

    # Batches: (scene, [(item, grasp rows, member)]) — per (object, scale), or per scene set.
    batches: dict = {}
    for i, (obj, grasps) in enumerate(items):
        for scale in np.unique(grasps.object_scale):
            idx = np.flatnonzero(grasps.object_scale == scale)
            target = find_set(scene_sets or (), obj, scale)
            if target is None:
                scene, member = _scene_for(hand, obj, float(scale), protocol, cache), 0
            else:
                scene, member = target, target.member(obj, scale)
            batches.setdefault(id(scene), (scene, []))[1].append((i, idx, member))

    for scene, parts in batches.values():
        world_grasps, world_params, members, n_worlds = [], [], [], []
        for i, idx, member in parts:
            grasps, drawn = items[i][1], outs[i]["drawn"]
            # World layout per grasp: [nominal, replica 1..k].
            params = nominal(len(idx) * (1 + k), friction=f0, object_mass=m0)
            if k:
                rep_rows = (idx[:, None] * k + np.arange(k)[None]).ravel()
                is_rep = np.tile(np.arange(1 + k) > 0, len(idx))
                merged = params.as_dict()
                for name, values in drawn.as_dict().items():
                    merged[name][is_rep] = values[rep_rows]
                params = WorldParams(**merged)
            world_grasps.append(grasps.take(np.repeat(idx, 1 + k)))
            world_params.append(params)
            members.append(np.full(len(idx) * (1 + k), member))
            n_worlds.append(len(idx) * (1 + k))
        all_grasps = world_grasps[0] if len(parts) == 1 else Grasps(**{
            f: np.concatenate([getattr(g, f) for g in world_grasps]) for f in Grasps.FIELDS})
        all_params = world_params[0] if len(parts) == 1 else WorldParams(**{
            f: np.concatenate([getattr(p, f) for p in world_params]) for f in WorldParams.__dataclass_fields__})
        all_params = all_params.with_members(np.concatenate(members))
        d, a, steps = run_disturbance(scene, all_grasps, all_params, backend, protocol,
                                      label_only=np.tile(np.arange(1 + k) > 0, sum(len(idx) for _, idx, _ in parts)))
        ok_all = protocol.holds(d, a).all(axis=1)
        start = 0
        total = sum(n_worlds)
        for (i, idx, _), nw in zip(parts, n_worlds):
            sl = slice(start, start + nw)
            start += nw
            ok = ok_all[sl].reshape(len(idx), 1 + k)
            o = outs[i]
            o["success"][idx] = ok[:, 0]
            o["disp"][idx] = d[sl].reshape(len(idx), 1 + k, 6)[:, 0]
            o["rot"][idx] = a[sl].reshape(len(idx), 1 + k, 6)[:, 0]
            if k:
                o["rep"][idx] = ok[:, 1:]
            o["steps"] += int(round(steps * nw / total))  # a shared batch's steps, by world share

    seconds = time.perf_counter() - t0
    results = []
    for o in outs:
        n, drawn = o["n"], o["drawn"]
        soft = o["rep"].mean(axis=1) if k else o["success"].astype(float)
        params_out = {} if drawn is None else {name: v.reshape(n, k) for name, v in drawn.recorded().items()}
        results.append(ValidationResult(
            success=o["success"], soft_success=soft, disp=o["disp"], rot_deg=o["rot"], replica_success=o["rep"],
            params=params_out, engine=backend.name, steps=o["steps"],
            seconds=seconds * o["n"] / max(sum(x["n"] for x in outs), 1),
            info={"impl": backend.impl, "replicas": k},
        ))
    return results
