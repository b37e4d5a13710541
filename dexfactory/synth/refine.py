"""Stage 2 — local hand refinement on a sim engine, then squeeze and pregrasp.

The object is fixed (``assemble(..., object_joint="fixed")``, body at the world origin, so the
world frame is the object frame) and gravity is off. Springs pull every template contact point
(fixed on its hand body) onto its object point: a wrench in ``Phase.xfrc`` on each contact
body, recomputed between short phases from the body poses the engine recorded (Dexonomy: normal
gain 500 N/m, tangential 100 N/m, 20 updates x 10 steps). The position targets follow the joints
(``ctrl`` = last recorded q), so the springs, not the actuators, shape the grasp. The updates are
a :class:`~dexfactory.sim.Loop` (:class:`SpringRule`): one engine call runs all of them, and on
the mjx engine the whole loop is one device program. The same rule runs on either engine.

After the last update each candidate's joints are clamped to the hand's safe range (what a
real station commands: ``hand.safe_lower/upper``, the safety margin inside the stops; a pose
past the stops themselves is rejected), then it is measured (hand-collider / object distances with
``mj_geomDistance``) and rejected on joint limits, penetration, a required contact group not
within 2 mm, or a contact-force QP residual above 1e-3. Survivors get

- ``squeeze_q`` = grasp + K^-1 J^T f, with f the balanced (internal) contact forces of the QP
  (``validate.metrics.balanced_contact_forces``) scaled so the strongest contact pushes with
  ``squeeze_normal_force`` newtons; K the actuator kp ("inverse P control", Dexonomy);
- ``pregrasp_q``: the fingers opened along J^T n (moving their closest points straight away
  from the object) until the colliders of each finger's last two links are
  ``pregrasp_clearance`` (4 cm) clear, or their joint limits stop them. The test closes the
  hand along the straight joint path from pregrasp to grasp, so a finger whose links would cut
  over 1 mm into the object on that path (``approach_checks`` points) opens less (:func:`_clear_approach`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import mujoco
import numpy as np

from dexfactory.batching import padded_batches
from dexfactory.protocol import PhysicsOptions
from dexfactory.scene.assemble import place_hand
from dexfactory.scene.frames import quat_to_mat
from dexfactory.scene.geometry import local_signed_distance
from dexfactory.sim import Loop, Phase, Rollout, Schedule, State
from dexfactory.synth.hostpool import HostPool
from dexfactory.validate.metrics import balanced_contact_forces, q1_epsilon_later, qp_residual

_PROTOCOL_FRICTION = PhysicsOptions().qp_friction()

# Reasons a candidate is rejected (stored per candidate for the report).
ACCEPTED, DIVERGED, JOINT_LIMITS, PENETRATION, MISSING_CONTACT, QP_RESIDUAL = range(6)
REJECT_REASONS = ("accepted", "diverged", "joint_limits", "penetration", "missing_contact", "qp_residual")
MAX_CONTACTS = 24  # padded contact count for the batched QP (one per hand collider at most)
_PROBE = 0.05  # m: distances beyond this are not needed (clearance target is 4 cm)


@dataclass
class RefineInputs:
    """N candidates for one scene: hand root pose in the object frame, template q, springs."""

    root_pos: np.ndarray  # (N, 3)
    root_quat: np.ndarray  # (N, 4) wxyz
    q: np.ndarray  # (N, dof) template joint angles
    contact_body: np.ndarray  # (N, C) scene body id of each template contact, -1 = padding
    contact_local: np.ndarray  # (N, C, 3) contact point in that body's frame
    required_bits: np.ndarray  # (N,) bitmask over hand contact groups that must touch
    targets: np.ndarray | None = None  # (N, C, 3) object point of each contact (stage 1); None = project
    target_normals: np.ndarray | None = None  # (N, C, 3) contact normals there, from the hand into the object

    def __len__(self) -> int:
        return int(self.root_pos.shape[0])


@dataclass
class RefineResult:
    """Per candidate (N rows): verdict, grasp/squeeze/pregrasp, contacts and analytic metrics."""

    reason: np.ndarray  # (N,) int, ACCEPTED or a reject code
    root_pos: np.ndarray  # (N, 3) refined hand root position, object frame (the root yields, see SpringRule)
    root_quat: np.ndarray  # (N, 4)
    grasp_q: np.ndarray  # (N, dof)
    squeeze_q: np.ndarray
    pregrasp_q: np.ndarray
    pregrasp_clearance: np.ndarray  # (N,) m, min finger-collider distance at pregrasp
    qp_residual: np.ndarray  # (N,)
    q1: np.ndarray  # (N,) (0 where rejected before the QP)
    n_contacts: np.ndarray  # (N,) hand bodies within contact_distance
    finger_contacts: np.ndarray  # (N,) bitmask over hand contact groups
    max_penetration: np.ndarray  # (N,) m
    contact_body: np.ndarray  # (N, MAX_CONTACTS) body of each measured contact, -1 = none
    contact_pos: np.ndarray  # (N, MAX_CONTACTS, 3) hand-side contact point, hand root frame
    contact_normal: np.ndarray  # (N, MAX_CONTACTS, 3) from the hand into the object, hand root frame
    physics_steps: int = 0  # steps per world executed by the engine
    q1_pending: tuple | None = None  # (rows, collect): Q1 still computing (``refine(defer_q1=True)``)

    @property
    def accepted(self) -> np.ndarray:
        return self.reason == ACCEPTED

    def finish(self) -> "RefineResult":
        """Wait for a deferred Q1 and fill it in; returns self."""
        if self.q1_pending is not None:
            rows, collect = self.q1_pending
            self.q1[rows] = collect()
            self.q1_pending = None
        return self

    def take(self, index) -> "RefineResult":
        """Rows ``index`` of every per-candidate field."""
        self.finish()
        out = {k: (v[index] if isinstance(v, np.ndarray) else v) for k, v in vars(self).items()}
        return RefineResult(**out)


# ----------------------------------------------------------------------------------------------
# small geometry helpers (numpy, batched)


def object_normals(obj, points: np.ndarray, scale: float, eps: float = 1e-4) -> np.ndarray:
    """Outward unit normals of the scaled object at (M, 3) points: central-difference SDF gradient."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(points) == 0:
        return points.copy()
    offsets = np.concatenate([np.eye(3), -np.eye(3)]) * eps
    probe = (points[:, None, :] + offsets[None]).reshape(-1, 3)
    d = obj.signed_distance(probe, scale=scale).reshape(-1, 6)
    grad = d[:, :3] - d[:, 3:]
    norm = np.linalg.norm(grad, axis=1, keepdims=True)
    return np.where(norm > 1e-12, grad / np.maximum(norm, 1e-12), np.array([0.0, 0.0, 1.0]))


def project_to_surface(obj, points: np.ndarray, scale: float, iters: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Closest object-surface points (and outward normals) of (M, 3) points, by SDF steps."""
    p = np.asarray(points, dtype=float).reshape(-1, 3).copy()
    for _ in range(iters):
        n = object_normals(obj, p, scale)
        p = p - obj.signed_distance(p, scale=scale)[:, None] * n
    return p, object_normals(obj, p, scale)


# ----------------------------------------------------------------------------------------------
# the scene-side bookkeeping


@dataclass
class _SceneInfo:
    colliders: np.ndarray  # geom ids
    collider_body: np.ndarray  # body id per collider
    collider_group: np.ndarray  # contact-group index per collider (-1 = none)
    group_names: list[str]
    group_bodies: list[np.ndarray]  # body ids per group
    finger_collider: np.ndarray  # bool per collider: on a finger (not the palm)
    tip_collider: np.ndarray  # bool per collider: on a finger's last two links (what the pregrasp opens)
    joint_group: np.ndarray  # (dof,) contact-group index of each hand joint's finger (-1 = none)
    dof_adr: np.ndarray
    qpos_adr: np.ndarray
    kp: np.ndarray  # (dof,)
    lower: np.ndarray  # the joints' stops: a pose past them is rejected
    upper: np.ndarray
    safe_lower: np.ndarray  # the range a station commands (the hand's safety margin inside the stops)
    safe_upper: np.ndarray
    pose_map: np.ndarray | None = None  # (dof, free) joint motion per free-joint motion (:func:`pose_map`); None = identity
    constrain: object = None  # the hand's ``Hand.constrain`` where it has couplings or held joints, else None


def pose_map(hand) -> np.ndarray | None:
    """How the hand's joints move when its free joints move: ``dq = E @ dz``.

    A free joint moves itself, a coupled joint moves ``ratio`` times its leader, a held joint
    does not move. The columns have disjoint supports, so ``Eᵀ diag(kp) E`` is diagonal.

    Args:
      hand: a :class:`~dexfactory.scene.hands.Hand`.

    Returns:
      ``E`` (dof, len(hand.free_joints)), or None for a hand without couplings or held joints.
    """
    if not (hand.config.couplings or hand.config.held_joints):
        return None
    return hand.free_joint_map()[0]


def scene_info(scene) -> _SceneInfo:
    """Collider/group/joint indices of a refinement scene.

    Args:
      scene: an assembled scene.

    Returns:
      Its collider, contact-group, joint and gain tables.
    """
    m = scene.model
    groups = scene.hand.contact_groups()
    names = list(groups)
    body_group = {}
    group_bodies = []
    for g, name in enumerate(names):
        ids = [scene.body_id(b) for b in groups[name]]
        group_bodies.append(np.array(ids, dtype=int))
        for b in ids:
            body_group[b] = g
    colliders = np.asarray(scene.hand_collider_geoms, dtype=int)
    collider_body = m.geom_bodyid[colliders].astype(int)
    collider_group = np.array([body_group.get(int(b), -1) for b in collider_body], dtype=int)
    palm = names.index("palm") if "palm" in names else -2
    root = int(scene.hand_bodies[0])
    finger = (collider_group != palm) & (collider_body != root)
    distal = {scene.body_id(b) for f, bodies in groups.items() if f != "palm" for b in bodies[-2:]}
    tip = finger & np.isin(collider_body, sorted(distal))
    joint_group = np.full(len(scene.hand.joint_names), -1, dtype=int)
    for f, cfg in scene.hand.config.fingers.items():
        joint_group[[scene.hand.joint_names.index(j) for j in cfg.joints]] = names.index(f)
    return _SceneInfo(
        colliders=colliders, collider_body=collider_body, collider_group=collider_group,
        group_names=names, group_bodies=group_bodies, finger_collider=finger, tip_collider=tip,
        joint_group=joint_group,
        dof_adr=np.asarray(scene.hand_dof_adr, dtype=int), qpos_adr=np.asarray(scene.hand_qpos_adr, dtype=int),
        kp=np.asarray(scene.nominal_kp, dtype=float)[np.asarray(scene.actuator_ids)],
        lower=np.asarray(scene.hand.lower, dtype=float), upper=np.asarray(scene.hand.upper, dtype=float),
        safe_lower=np.asarray(scene.hand.safe_lower, dtype=float), safe_upper=np.asarray(scene.hand.safe_upper, dtype=float),
        pose_map=(E := pose_map(scene.hand)), constrain=None if E is None else scene.hand.constrain,
    )


def _limited(info: _SceneInfo, q: np.ndarray) -> np.ndarray:
    """``q`` clamped to the safe range, then the hand's couplings and held joints applied."""
    q = np.clip(q, info.safe_lower, info.safe_upper)
    return q if info.constrain is None else info.constrain(q)


def _free_step(info: _SceneInfo, g: np.ndarray, weight: np.ndarray | None = None) -> np.ndarray:
    """A joint-space vector restricted to the motions the hand can make: ``E (EᵀWE)⁻¹ Eᵀ g``.

    Args:
      info: the scene's tables (``pose_map`` None: ``g / weight`` itself).
      g: (dof,) a joint torque or gradient.
      weight: (dof,) diagonal joint stiffness (``kp``), or None for ones.

    Returns:
      (dof,) the joint motion; coupled joints move with their leaders, held joints not at all.
    """
    w = np.ones_like(g) if weight is None else weight
    if info.pose_map is None:
        return g / w
    E = info.pose_map
    return E @ ((E.T @ g) / np.maximum((E * E).T @ w, 1e-12))


def group_bits(info: _SceneInfo, names) -> int:
    """Bitmask of the named contact groups (finger names or "palm").

    Args:
      info: the scene's tables (:func:`scene_info`).
      names: contact-group names.

    Returns:
      The bitmask (bit i = ``info.group_names[i]``).

    Raises:
      KeyError: a name is not a contact group of the hand.
    """
    bits = 0
    for name in names:
        if name not in info.group_names:
            raise KeyError(f"unknown contact group {name!r}; hand groups are {info.group_names}")
        bits |= 1 << info.group_names.index(name)
    return bits


def template_local_contacts(scene, template, cache: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A template's contacts as (scene body id, point in that body's frame) at the template's q.

    Args:
      scene: a scene of the template's hand.
      template: a :class:`~dexfactory.synth.templates.Template`.
      cache: a dict kept across calls (one entry per template and scene layout), or None.

    Returns:
      ``(bodies (C,), points (C, 3))``.
    """
    # Keyed by content, not id(): a worker gets fresh template objects with every unit, and a
    # freed template's id can come back on another one (which then got its contacts).
    key = (tuple(template.q), tuple((c.body, tuple(c.point)) for c in template.contacts), scene.model.nbody)
    if cache is not None and key in cache:
        return cache[key]
    m = scene.model
    d = mujoco.MjData(m)
    place_hand(scene, d, np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0]), np.asarray(template.q))
    bodies, local = [], []
    for c in template.contacts:
        b = scene.body_id(c.body)
        R = d.xmat[b].reshape(3, 3)
        bodies.append(b)
        local.append(R.T @ (np.asarray(c.point, dtype=float) - d.xpos[b]))
    out = (np.array(bodies, dtype=int), np.array(local, dtype=float).reshape(-1, 3))
    if cache is not None:
        cache[key] = out
    return out


def candidate_inputs(scene, templates: list, root_pos: np.ndarray, root_quat: np.ndarray,
                     targets: np.ndarray | None = None, target_normals: np.ndarray | None = None,
                     cache: dict | None = None) -> RefineInputs:
    """Stage-2 inputs of N candidates on ``scene`` (one object and scale): each a template and
    the hand root pose stage 1 found for it.

    Args:
      scene: the fixed-object refinement scene.
      templates: (N,) the template of each candidate.
      root_pos: (N, 3) hand root positions, object frame.
      root_quat: (N, 4) wxyz.
      targets: (N, K, 3) object points of the template contacts (stage 1), or None to project
        the contacts onto the surface.
      target_normals: (N, K, 3) contact normals there (from the hand into the object).
      cache: template contacts per (template, scene layout), see :func:`template_local_contacts`.

    Returns:
      The :class:`RefineInputs` (contacts padded to ``K``, or to the most any template has).
    """
    info = scene_info(scene)
    n = len(templates)
    k = targets.shape[1] if targets is not None else max((len(t.contacts) for t in templates), default=1)
    body = np.full((n, k), -1, dtype=int)
    local = np.zeros((n, k, 3))
    q = np.zeros((n, scene.dof))
    req = np.zeros(n, dtype=np.int64)
    for row, tpl in enumerate(templates):
        b, p = template_local_contacts(scene, tpl, cache)
        body[row, : len(b)] = b
        local[row, : len(b)] = p
        q[row] = tpl.q
        req[row] = group_bits(info, tpl.required_groups)
    return RefineInputs(root_pos=root_pos, root_quat=root_quat, q=q, contact_body=body, contact_local=local,
                        required_bits=req, targets=targets, target_normals=target_normals)


def _collider_distances(scene, data, info: _SceneInfo, distmax: float, which=None):
    """Min distance of each hand collider to the object, and the (hand, object) closest points."""
    m = scene.model
    idx = np.arange(len(info.colliders)) if which is None else np.flatnonzero(which)
    dist = np.full(len(info.colliders), distmax)
    hand_pt = np.zeros((len(info.colliders), 3))
    obj_pt = np.zeros((len(info.colliders), 3))
    fromto = np.zeros(6)
    for i in idx:
        g = int(info.colliders[i])
        for o in scene.object_geoms:
            d = mujoco.mj_geomDistance(m, data, g, int(o), distmax, fromto)
            if d < dist[i]:
                dist[i] = d
                hand_pt[i] = fromto[:3]
                obj_pt[i] = fromto[3:]
    return dist, hand_pt, obj_pt


# ----------------------------------------------------------------------------------------------
# stage 2


# MuJoCo geom types a pushing collider's penetration is measured for exactly (others: their box).
_PUSHER_KINDS = {int(mujoco.mjtGeom.mjGEOM_BOX): "box", int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere",
                 int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule"}


@dataclass(frozen=True)
class SpringRule:
    """Stage 2's spring updates as a :class:`~dexfactory.sim.LoopRule` (one formula, numpy or JAX).

    Block ``k < springs``: a spring wrench pulls each template contact (a point fixed on its
    hand body) onto its object point: normal gain along the contact normal, tangential gain
    across it, capped per contact, applied at the body's centre of mass with its torque. The
    position targets follow the joints (``ctrl`` = q), and the hand root, a loose weld, backs
    out of the object (below). Later blocks release: no springs, targets at the reached q.

    The root's backing out (Dexonomy frees the root; ours is a mocap weld): each pushing
    collider (the palm's, and the fingers' at ``finger_root_share``) finds the deepest of the
    object's surface samples inside it; one deeper than ``root_slack`` pushes the root along
    the object normal there by its depth (times its share), at most ``max_root_step`` a block.
    Sampled rather than exact (``mj_geomDistance`` is host-only), it only proposes candidates:
    the refined grasp's penetration is measured exactly afterwards (:func:`measure`).

    Attributes:
      springs: blocks with springs on.
      normal_gain, tangent_gain, max_force: the springs (N/m, N/m, N).
      qpos_adr: the hand joints' qpos addresses; actuator_ids: their actuators; nu, nbody, nq: sizes.
      root_qpos_adr: the welded root's free-joint qpos address; root_body: its body.
      pushers: ``(body, kind, size, pos, quat, share)`` per pushing collider, in its body's frame.
      max_root_step, root_slack: m.
    """

    springs: int
    normal_gain: float
    tangent_gain: float
    max_force: float
    qpos_adr: tuple
    actuator_ids: tuple
    nu: int
    nbody: int
    nq: int
    root_qpos_adr: int
    root_body: int = 1
    pushers: tuple = ()
    max_root_step: float = 0.0
    root_slack: float = 0.0

    reads = ("qpos", "xpos", "xquat", "xipos")

    @property
    def writes(self) -> tuple[str, ...]:
        return ("ctrl", "xfrc") + (("mocap_pos", "qpos") if self.pushers else ())

    @classmethod
    def of(cls, scene, info: "_SceneInfo", config) -> "SpringRule":
        """The rule of a refinement scene under a ``RefineConfig``.

        Args:
          scene: the fixed-object refinement scene (one mocap: the hand root).
          info: its tables (:func:`scene_info`).
          config: the ``RefineConfig``.

        Returns:
          The rule (``config.iterations`` spring blocks).
        """
        m = scene.model
        pushers = []
        if config.move_root:
            palm = info.group_names.index("palm") if "palm" in info.group_names else -2
            share = np.where((info.collider_group == palm) | ~info.finger_collider, 1.0, config.finger_root_share)
            for g, w in zip(info.colliders, share):
                if w <= 0:
                    continue
                kind = _PUSHER_KINDS.get(int(m.geom_type[g]))
                size, pos = m.geom_size[g], m.geom_pos[g]
                if kind is None:  # a mesh/cylinder/ellipsoid collider: its bounding box stands in
                    kind, size = "box", m.geom_aabb[g][3:]
                    pos = pos + quat_to_mat(m.geom_quat[g]) @ m.geom_aabb[g][:3]
                pushers.append((int(m.geom_bodyid[g]), kind, tuple(map(float, size)), tuple(map(float, pos)),
                                tuple(map(float, m.geom_quat[g])), float(w)))
        if pushers and m.nmocap != 1:
            raise ValueError(f"stage 2 moves one mocap hand root; this scene has {m.nmocap} mocap bodies")
        return cls(springs=config.iterations, normal_gain=config.normal_gain, tangent_gain=config.tangent_gain,
                   max_force=config.max_spring_force, qpos_adr=tuple(map(int, info.qpos_adr)),
                   actuator_ids=tuple(map(int, scene.actuator_ids)), nu=m.nu, nbody=m.nbody, nq=m.nq,
                   root_qpos_adr=int(scene.root_qpos_adr), root_body=int(scene.hand_bodies[0]), pushers=tuple(pushers),
                   max_root_step=config.max_root_step, root_slack=config.root_slack)

    def __call__(self, xp, k, data, inputs, carry):
        on = k < self.springs
        qpos = data["qpos"]
        select = np.zeros((len(self.qpos_adr), self.nu))  # hand joint -> its actuator
        select[np.arange(len(self.qpos_adr)), list(self.actuator_ids)] = 1.0
        writes = {"ctrl": qpos[:, list(self.qpos_adr)] @ select,
                  "xfrc": xp.where(on, self.wrenches(xp, data, inputs), 0.0)}
        if not self.pushers:
            return writes, carry
        push = xp.where(on, self.root_push(xp, data, inputs, carry), 0.0)
        root = carry["root_pos"] + push
        shift = np.zeros((3, self.nq))  # the welded root's free joint moves with its mocap
        shift[np.arange(3), self.root_qpos_adr + np.arange(3)] = 1.0
        writes.update(mocap_pos=root[:, None, :], qpos=qpos + push @ shift)
        return writes, {"root_pos": root}

    def wrenches(self, xp, data, inputs):
        """(W, nbody, 6) ``xfrc_applied`` of the springs at the recorded body poses."""
        body = inputs["contact_body"]
        valid = body >= 0
        b = xp.where(valid, body, 0)[..., None]
        pose = {f: xp.take_along_axis(data[f], b, axis=1) for f in ("xpos", "xquat", "xipos")}  # (W, C, .)
        rot = quat_to_mat(pose["xquat"], xp)
        p = pose["xpos"] + xp.einsum("ncij,ncj->nci", rot, inputs["contact_local"])
        n = inputs["target_normals"]
        d = inputs["targets"] - p
        dn = xp.sum(d * n, axis=-1, keepdims=True) * n
        force = self.normal_gain * dn + self.tangent_gain * (d - dn)
        mag = xp.linalg.norm(force, axis=-1, keepdims=True)
        force = force * xp.minimum(1.0, self.max_force / xp.maximum(mag, 1e-12)) * valid[..., None]
        wrench = xp.concatenate([force, xp.cross(p - pose["xipos"], force)], axis=-1)
        onehot = (b == xp.arange(self.nbody)) & valid[..., None]  # (W, C, nbody)
        return xp.einsum("ncb,nck->nbk", onehot.astype(wrench.dtype), wrench)

    def root_push(self, xp, data, inputs, carry):
        """(W, 3) the root's step out of the object this block (see the class doc)."""
        points, normals = inputs["surface_points"], inputs["surface_normals"]  # (W, S, 3), outward
        # At the commanded root pose (the mocap, where the grasp is stored), not where contact
        # forces have pushed the weld to: each body's pose relative to the physical root.
        root_rot = quat_to_mat(data["xquat"][:, self.root_body], xp)
        mocap_rot = quat_to_mat(inputs["root_quat"], xp)
        pushes = []
        for body, kind, size, pos, quat, share in self.pushers:
            body_rot = quat_to_mat(data["xquat"][:, body], xp)
            rel_rot = xp.einsum("nji,njk->nik", root_rot, body_rot)
            rel_pos = xp.einsum("nji,nj->ni", root_rot, data["xpos"][:, body] - data["xpos"][:, self.root_body])
            body_rot = mocap_rot @ rel_rot
            rot = body_rot @ quat_to_mat(np.asarray(quat))  # geom -> world
            centre = carry["root_pos"] + xp.einsum("nij,nj->ni", mocap_rot, rel_pos) + \
                xp.einsum("nij,j->ni", body_rot, np.asarray(pos))
            local = xp.einsum("nji,nsj->nsi", rot, points - centre[:, None, :])
            depth = -local_signed_distance(kind, size, local, xp=xp)  # (W, S), > 0 inside the collider
            j = xp.argmax(depth, axis=1)[:, None]
            deepest = xp.take_along_axis(depth, j, axis=1)
            normal = xp.take_along_axis(normals, j[..., None], axis=1)[:, 0]
            pushes.append(xp.where(deepest > self.root_slack, share * deepest * normal, 0.0))
        pushes = xp.stack(pushes, axis=1)  # (W, P, 3)
        push = xp.maximum(pushes.max(axis=1), 0.0) + xp.minimum(pushes.min(axis=1), 0.0)
        norm = xp.linalg.norm(push, axis=-1, keepdims=True)
        push = push * xp.minimum(1.0, self.max_root_step / xp.maximum(norm, 1e-12))
        return xp.where(xp.isfinite(push), push, 0.0)  # a diverged world does not move its root


_SURFACE_CACHE: dict = {}


def surface_points(obj, scale: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` evenly spread outer-surface points of the scaled object and their outward normals:
    what the root's backing-out measures with (fixed seed, cached per object and scale).

    The part corners on the outer surface (box corners, mesh vertices) come first, then
    farthest-point sampling over dense random samples fills the rest. Random samples alone
    leave holes: the deepest point of a ball pressed into the palm fell in one, 0.4 mm short of
    the true 0.65 mm penetration, below ``root_slack``.

    Args:
      obj: an ``ObjectAsset``.
      scale: its scale.
      n: points.

    Returns:
      ``(points (n, 3), normals (n, 3))`` in the object frame.
    """
    key = (obj.id, len(obj.parts), int(n))  # at unit scale: a uniform scale only stretches them
    if key not in _SURFACE_CACHE:
        if len(_SURFACE_CACHE) > 256:
            _SURFACE_CACHE.clear()
        corners = []
        for part in obj.parts:
            local = part.vertices if part.kind == "mesh" else (
                np.array(np.meshgrid(*[[-1.0, 1.0]] * 3)).reshape(3, -1).T * part.size[:3] if part.kind == "box" else None)
            if local is not None:
                corners.append(local @ part.rotation.T + part.pos)
        corners = np.concatenate(corners) if corners else np.zeros((0, 3))
        corners = corners[obj.signed_distance(corners) > -1e-6] if len(corners) else corners  # not hidden
        dense, dense_n = obj.surface_samples(3 * n, np.random.default_rng(0))
        pool = np.concatenate([corners, dense])
        normals = np.concatenate([object_normals(obj, corners, 1.0), dense_n]) if len(corners) else dense_n
        # Greedy farthest-point sampling from the corners (or one sample when there are none).
        seeds = np.arange(len(corners)) if 0 < len(corners) <= n else np.array([len(corners)])
        x, y, z = pool.T.copy()  # squared distances per axis: the loop's cost, not the sqrt
        dist = np.full(len(pool), np.inf)
        chosen = list(seeds)
        for i in list(seeds) + [None] * (n - len(seeds)):
            if i is None:
                i = int(np.argmax(dist))
                chosen.append(i)
            np.minimum(dist, (x - x[i]) ** 2 + (y - y[i]) ** 2 + (z - z[i]) ** 2, out=dist)
        _SURFACE_CACHE[key] = (pool[chosen], normals[chosen])
    points, normals = _SURFACE_CACHE[key]
    return points * float(scale), normals


def contact_points_world(scene, inputs: RefineInputs, xpos, xquat) -> np.ndarray:
    """Template contact points in the world frame from body poses.

    Args:
      scene: the refinement scene.
      inputs: the candidates.
      xpos: (N, nbody, 3) body positions.
      xquat: (N, nbody, 4) body orientations.

    Returns:
      (N, C, 3) points (padding rows at body 0).
    """
    n = len(inputs)
    body = np.where(inputs.contact_body >= 0, inputs.contact_body, 0)
    rows = np.arange(n)[:, None]
    rot = quat_to_mat(xquat[rows, body])
    return xpos[rows, body] + np.einsum("ncij,ncj->nci", rot, inputs.contact_local)


def refine(scene, backend, inputs: RefineInputs, config, pool=None, defer_q1: bool = False) -> RefineResult:
    """Run stage 2 for N candidates on ``scene`` (object fixed) with ``backend``; see module doc.

    ``config`` is a :class:`dexfactory.synth.config.RefineConfig`; ``pool`` a
    :class:`~dexfactory.synth.hostpool.HostPool` for the per-candidate geometry (None = in
    this process). The mjx engine pads each batch to a bucket size itself, so any N compiles
    one of a handful of shapes. ``defer_q1`` returns before the Q1 hulls (a metric, not a
    filter) are done, so they compute while the caller validates; ``finish()`` fills them in.

    Args:
      scene: the fixed-object refinement scene.
      backend: the sim engine.
      inputs: the candidates (:func:`candidate_inputs`).
      config: the ``RefineConfig``.
      pool: a host pool, or None.
      defer_q1: return before Q1 is computed.

    Returns:
      A :class:`RefineResult` over the N candidates.
    """
    result = _drive([_refine_program(scene, inputs, config, pool)],
                    lambda schedule, state, members: backend.run(scene, schedule, state, record=_RECORD))[0]
    return result if defer_q1 else result.finish()


# What stage 2's rollouts record: joints, and the body poses its springs and measures use.
_RECORD = ("qpos", "xpos", "xquat", "xipos")


def refine_many(scene_set, backend, items, config, pool=None) -> list[RefineResult]:
    """Stage 2 for several chunks at once: each runs its own :func:`refine` (host geometry on
    its member's scene), but every physics step of all of them is one engine batch on
    ``scene_set``, each world holding its chunk's member (:mod:`dexfactory.scene.layout`).

    Args:
      scene_set: a fixed-object :class:`~dexfactory.scene.layout.SceneSet`.
      backend: the sim engine.
      items: ``[(member scene, RefineInputs)]``, member scenes of ``scene_set``.
      config: the ``RefineConfig``.
      pool: a host pool, or None.

    Returns:
      One :class:`RefineResult` per item, Q1 deferred (``finish()`` fills it in).
    """
    from dexfactory.randomize import nominal

    programs = [_refine_program(scene, inputs, config, pool) for scene, inputs in items]
    members = [scene_set.member(scene.obj, scene.scale) for scene, _ in items]

    def run(schedule, state, world_members):
        params = nominal(state.n_worlds).with_members(world_members)
        return backend.run(scene_set, schedule, state, params, record=_RECORD)

    return _drive(programs, run, members)


def _drive(programs, run, members=None):
    """Step stage-2 programs in lockstep: each yields ``(schedule, state)``; their requests
    (the same phases, per-world inputs stacked) run as one ``run(schedule, state, members)``
    call and each gets its rows' ``Rollout`` back. Returns the programs' results."""
    members = members or [0] * len(programs)
    results: list = [None] * len(programs)
    requests = {}
    for i, p in enumerate(programs):
        try:
            requests[i] = next(p)
        except StopIteration as stop:  # no physics (never: stage 2 always settles first)
            results[i] = stop.value
    while requests:
        order = sorted(requests)
        scheds = [requests[i][0] for i in order]
        states = [requests[i][1] for i in order]
        sizes = [s.n_worlds for s in states]
        if len(order) == 1:
            schedule, state, world_members = scheds[0], states[0], np.full(sizes[0], members[order[0]])
        else:
            schedule = Schedule(tuple(_stack_phases([s.phases[k] for s in scheds]) for k in range(len(scheds[0].phases))))
            state = State(**{f: np.concatenate([getattr(s, f) for s in states]) for f in State.__dataclass_fields__})
            world_members = np.concatenate([np.full(n, members[i]) for i, n in zip(order, sizes)])
        out = run(schedule, state, world_members)
        start = 0
        for i, n in zip(order, sizes):
            rows = np.arange(start, start + n)
            start += n
            part = out if len(order) == 1 else Rollout(
                records={k: v[rows] for k, v in out.records.items()}, record_phase=out.record_phase,
                final=out.final.take(rows), diverged=out.diverged[rows], steps=out.steps, info=out.info,
                carry={k: v[rows] for k, v in out.carry.items()})
            try:
                requests[i] = programs[i].send(part)
            except StopIteration as stop:
                results[i] = stop.value
                del requests[i]
    return results


def _stack_phases(phases: list) -> Phase | Loop:
    """One phase over the stacked worlds of several same-shaped phases (per-world inputs
    concatenated; the phases must agree in everything else)."""
    first = phases[0]
    if isinstance(first, Loop):
        if any(not isinstance(p, Loop) or (p.rule, p.iterations, p.steps) != (first.rule, first.iterations, first.steps)
               for p in phases):
            raise ValueError("stage-2 loops of different rules or lengths cannot run in one batch")
        return replace(first, inputs={k: np.concatenate([p.inputs[k] for p in phases]) for k in first.inputs},
                       carry={k: np.concatenate([p.carry[k] for p in phases]) for k in first.carry})
    if any(isinstance(p, Loop) for p in phases):
        raise ValueError("stage-2 phases and loops cannot run in one batch")
    stacked = {}
    for k in ("ctrl", "mocap_pos", "object_force", "xfrc"):
        values = [getattr(p, k) for p in phases]
        if any(v is not None for v in values):
            if any(v is None for v in values):
                raise ValueError(f"stage-2 phases disagree on {k!r}: cannot run them in one batch")
            stacked[k] = np.concatenate(values)
    if len({(p.name, p.steps, p.record_every) for p in phases}) > 1:
        raise ValueError("stage-2 phases of different length cannot run in one batch")
    return replace(first, **stacked)


def _refine_program(scene, inputs: RefineInputs, config, pool=None):
    """Stage 2 of :func:`refine` as a generator: yields ``(schedule, state)`` for the engine,
    is sent each ``Rollout``, returns the :class:`RefineResult` (Q1 deferred).

    One engine call: the spring loop (``config.iterations`` updates and a release of the same
    length, :class:`SpringRule`). Without stage-1 targets the contacts are first projected onto
    the surface from where one settle step leaves them, which takes a call of its own.
    """
    m = scene.model
    info = scene_info(scene)
    qpos0 = scene.initial_qpos(inputs.q)
    state = State.initial(m, qpos0, ctrl=_ctrl_rows(scene, inputs.q),
                          mocap_pos=inputs.root_pos[:, None, :], mocap_quat=inputs.root_quat[:, None, :])
    steps = 0
    if inputs.targets is None:
        out = yield Schedule((Phase("settle", 1),)), state
        steps += 1
        start_pts = contact_points_world(scene, inputs, out.records["xpos"][:, -1], out.records["xquat"][:, -1])
        targets, outward = project_to_surface(scene.obj, start_pts.reshape(-1, 3), scene.scale)
        targets = targets.reshape(start_pts.shape)
        target_normals = -outward.reshape(start_pts.shape)  # contact normals point into the object
        state = out.final
    else:
        targets, target_normals = inputs.targets, inputs.target_normals
    rule = SpringRule.of(scene, info, config)
    n = len(inputs)
    loop_inputs = {"contact_body": inputs.contact_body.astype(np.int32), "contact_local": inputs.contact_local,
                   "targets": np.asarray(targets, dtype=float), "target_normals": np.asarray(target_normals, dtype=float)}
    if rule.pushers:
        # float32: what the device holds anyway, and half the host copy when chunks are stacked.
        pts, nrm = (a.astype(np.float32) for a in surface_points(scene.obj, scene.scale, config.root_samples))
        loop_inputs.update(surface_points=np.broadcast_to(pts, (n,) + pts.shape),
                           surface_normals=np.broadcast_to(nrm, (n,) + nrm.shape),
                           root_quat=np.asarray(inputs.root_quat, dtype=float))
    loop = Loop("springs", config.iterations + 1, config.substeps, rule, inputs=loop_inputs,
                carry={"root_pos": inputs.root_pos.astype(float).copy()} if rule.pushers else {})
    out = yield Schedule((loop,)), state
    steps += loop.total_steps
    root_pos = out.carry.get("root_pos", inputs.root_pos).astype(float)
    grasp_q = np.where(np.isfinite(out.final.qpos), out.final.qpos, 0.0)[:, info.qpos_adr]
    inputs = replace(inputs, root_pos=root_pos)
    result = measure(scene, inputs, grasp_q, out.diverged, config, info, pool, defer_q1=True)
    result.physics_steps = steps
    return result


def _ctrl_rows(scene, q: np.ndarray) -> np.ndarray:
    ctrl = np.zeros((q.shape[0], scene.model.nu))
    ctrl[:, scene.actuator_ids] = q
    return ctrl


def _distance_rows(scene, root_pos, root_quat, grasp_q, diverged, info: _SceneInfo):
    """Per candidate and hand collider: distance to the object and the closest points."""
    data = mujoco.MjData(scene.model)
    n, ncol = len(grasp_q), len(info.colliders)
    dist = np.full((n, ncol), _PROBE)
    hand_pts = np.zeros((n, ncol, 3))
    obj_pts = np.zeros((n, ncol, 3))
    for i in np.flatnonzero(~diverged):
        place_hand(scene, data, root_pos[i], root_quat[i], grasp_q[i])
        dist[i], hand_pts[i], obj_pts[i] = _collider_distances(scene, data, info, _PROBE)
    return dist, hand_pts, obj_pts


def _squeeze_pregrasp_rows(scene, root_pos, root_quat, grasp_q, hand_pts, bodies, forces, mask,
                           info: _SceneInfo, config):
    """Per accepted candidate: squeeze targets from its QP forces, then the opened pregrasp."""
    data = mujoco.MjData(scene.model)
    squeeze_q = grasp_q.copy()
    pregrasp_q = grasp_q.copy()
    clearance = np.zeros(len(grasp_q))
    for i in range(len(grasp_q)):
        place_hand(scene, data, root_pos[i], root_quat[i], grasp_q[i])
        squeeze_q[i] = _squeeze(scene, data, info, grasp_q[i], hand_pts[i], bodies[i], forces[i], mask[i], config)
        pregrasp_q[i], clearance[i] = _pregrasp(scene, data, info, root_pos[i], root_quat[i], grasp_q[i], config)
        if config.approach_checks:
            pregrasp_q[i], clearance[i] = _clear_approach(scene, data, info, root_pos[i], root_quat[i], grasp_q[i],
                                                          pregrasp_q[i], clearance[i], config)
    return squeeze_q, pregrasp_q, clearance


def measure(scene, inputs: RefineInputs, grasp_q: np.ndarray, diverged: np.ndarray, config, info=None,
            pool=None, defer_q1: bool = False) -> RefineResult:
    """Filters and metrics of refined grasps; squeeze and pregrasp of the survivors (Q1
    deferred with ``defer_q1``, see ``refine``).

    Args:
      scene: the refinement scene.
      inputs: the candidates.
      grasp_q: (N, dof) refined joint angles.
      diverged: (N,) rows whose physics diverged.
      config: the ``RefineConfig``.
      info: the scene's tables, or None to compute them.
      pool: a host pool, or None.
      defer_q1: return before Q1 is computed.

    Returns:
      A :class:`RefineResult`.
    """
    m = scene.model
    info = info or scene_info(scene)
    pool = pool or HostPool(0)
    friction = scene.physics.qp_friction()  # the QPs see the contact pairs' own friction
    n, dof = grasp_q.shape
    reason = np.where(diverged, DIVERGED, ACCEPTED)
    tol = np.radians(0.5)  # MuJoCo joint limits are soft: a joint resting on one may sit a hair beyond it
    limits_bad = ((grasp_q < info.lower - tol) | (grasp_q > info.upper + tol)).any(axis=1)
    # Stored joints are position targets, and a real station clamps targets to the safe range:
    # measure (and validate) the grasp it can command, not the last degrees before the stops.
    grasp_q = _limited(info, grasp_q)
    dist, hand_pts, obj_pts = pool.map_rows(_distance_rows, scene,
                                            (inputs.root_pos, inputs.root_quat, grasp_q, np.asarray(diverged, bool)), info)
    reason[(reason == ACCEPTED) & limits_bad] = JOINT_LIMITS
    max_pen = np.maximum(-dist.min(axis=1), 0.0)
    reason[(reason == ACCEPTED) & (max_pen > config.max_penetration)] = PENETRATION
    touching = dist <= config.contact_distance  # (n, ncol)
    bits = np.zeros(n, dtype=np.int64)
    for g in range(len(info.group_names)):
        bits |= (touching[:, info.collider_group == g].any(axis=1).astype(np.int64)) << g
    reason[(reason == ACCEPTED) & ((bits & inputs.required_bits) != inputs.required_bits)] = MISSING_CONTACT
    body_touch = np.zeros((n, m.nbody), dtype=bool)
    for j, b in enumerate(info.collider_body):
        body_touch[:, b] |= touching[:, j]
    n_contacts = body_touch.sum(axis=1)

    # Contacts for the QP: one per touching collider, object-side point, normal into the object.
    order = np.argsort(~touching, axis=1, kind="stable")[:, :MAX_CONTACTS]
    rows = np.arange(n)[:, None]
    mask = touching[rows, order]
    pts = obj_pts[rows, order]
    normals_out = object_normals(scene.obj, pts.reshape(-1, 3), scene.scale).reshape(pts.shape)
    qp = np.ones(n)
    q1 = np.zeros(n)
    live = np.flatnonzero((reason == ACCEPTED) & (mask.sum(axis=1) > 0))
    if len(live):
        qp[live] = qp_residuals(pts[live], -normals_out[live], mask[live], config, friction)
    reason[(reason == ACCEPTED) & (qp > config.max_qp_residual)] = QP_RESIDUAL
    acc = np.flatnonzero(reason == ACCEPTED)

    squeeze_q = grasp_q.copy()
    pregrasp_q = grasp_q.copy()
    clearance = np.zeros(n)
    q1_pending = None
    if len(acc):
        # Started first: the hulls run on threads while the squeeze and pregrasp run in the pool.
        q1_pending = (acc, q1_epsilon_later(pts[acc], -normals_out[acc], mu=friction[0], mask=mask[acc]))
        forces = _padded_forces(pts[acc], -normals_out[acc], mask[acc], friction)
        squeeze_q[acc], pregrasp_q[acc], clearance[acc] = pool.map_rows(
            _squeeze_pregrasp_rows, scene,
            (inputs.root_pos[acc], inputs.root_quat[acc], grasp_q[acc], hand_pts[rows[acc], order[acc]],
             info.collider_body[order[acc]], forces, mask[acc]), info, config)

    # Contacts in the hand root frame (for template growth).
    rot = quat_to_mat(inputs.root_quat)  # root -> object
    c_body = np.where(mask, info.collider_body[order], -1)
    hand_side = hand_pts[rows, order]
    c_pos = np.einsum("nji,ncj->nci", rot, hand_side - inputs.root_pos[:, None, :])
    c_nrm = np.einsum("nji,ncj->nci", rot, -normals_out)  # template convention: hand -> object
    pad = MAX_CONTACTS - c_body.shape[1]
    if pad > 0:
        c_body = np.pad(c_body, ((0, 0), (0, pad)), constant_values=-1)
        c_pos = np.pad(c_pos, ((0, 0), (0, pad), (0, 0)))
        c_nrm = np.pad(c_nrm, ((0, 0), (0, pad), (0, 0)))
    result = RefineResult(
        reason=reason, root_pos=inputs.root_pos.copy(), root_quat=inputs.root_quat.copy(), grasp_q=grasp_q, squeeze_q=squeeze_q, pregrasp_q=pregrasp_q,
        pregrasp_clearance=clearance, qp_residual=qp, q1=q1, n_contacts=n_contacts,
        finger_contacts=bits, max_penetration=max_pen,
        contact_body=c_body, contact_pos=c_pos * (c_body[..., None] >= 0), contact_normal=c_nrm * (c_body[..., None] >= 0),
        q1_pending=q1_pending,
    )
    return result if defer_q1 else result.finish()


def qp_residuals(points, normals, mask, config, friction: tuple[float, float] = _PROTOCOL_FRICTION) -> np.ndarray:
    """Friction-cone QP residual of each contact set (rows; normals into the object).

    The QP runs a fixed number of FISTA iterations in float32, and 400 do not always converge
    (docs/architecture.md, tuning notes). With ``qp_retry_iters`` (default 0: off, see
    ``RefineConfig``) the sets over ``max_qp_residual`` are solved again, longer, before they
    count as rejected.

    Args:
      points: (N, k, 3) contact points; normals: (N, k, 3) unit normals into the object.
      mask: (N, k) bool, real contacts.
      config: :class:`~dexfactory.synth.config.RefineConfig` (threshold, retry iterations).
      friction: ``(mu, torsional)``, default the protocol's (``PhysicsOptions.qp_friction``).

    Returns:
      (N,) residuals.
    """
    def solve(rows, **iters):
        return _padded(qp_residual, points[rows], normals[rows], mask[rows], mu=friction[0], torsional=friction[1], **iters)

    qp = solve(slice(None))
    if config.qp_retry_iters:
        again = np.flatnonzero(qp > config.max_qp_residual)
        if len(again):
            qp[again] = np.minimum(qp[again], solve(again, iters=config.qp_retry_iters))
    return qp


# QP batches: 256, 1,024 or slices of 4,096 rows (each size is a JAX compile).
_MIN_QP_BATCH, _MAX_QP_BATCH = 256, 4096


def _pad_contacts(points, normals, mask):
    k = points.shape[1]
    if k < MAX_CONTACTS:
        extra = MAX_CONTACTS - k
        points = np.pad(points, ((0, 0), (0, extra), (0, 0)))
        normals = np.pad(normals, ((0, 0), (0, extra), (0, 0)))
        normals[:, k:, 2] = 1.0
        mask = np.pad(mask, ((0, 0), (0, extra)))
    normals = np.where(mask[..., None], normals, np.array([0.0, 0.0, 1.0]))
    return points, normals, mask


def _padded(fn, points, normals, mask, **kw):
    points, normals, mask = _pad_contacts(points, normals, mask)
    return np.concatenate([np.asarray(fn(points[i], normals[i], mask=mask[i].astype(np.float32), **kw))[:keep]
                           for i, keep in padded_batches(len(points), _MIN_QP_BATCH, _MAX_QP_BATCH)])


def _padded_forces(points, normals, mask, friction: tuple[float, float]):
    """Balanced squeeze forces (N, k, 3) for the unpadded contacts, in the QP's padded batches."""
    def forces(p, n, mask, **kw):
        return balanced_contact_forces(p, n, mask=mask, **kw)[0]

    return _padded(forces, points, normals, mask, mu=friction[0], torsional=friction[1])[:, :points.shape[1]]


def _squeeze(scene, data, info: _SceneInfo, q, hand_pts, bodies, forces, mask, config) -> np.ndarray:
    """grasp + K^-1 J^T f: the targets whose actuator torques press with the QP's forces."""
    m = scene.model
    fmax = np.linalg.norm(forces[mask], axis=-1).max() if mask.any() else 0.0
    if fmax <= 1e-9:
        return q.copy()
    f = forces * (config.squeeze_normal_force / fmax)
    jacp = np.zeros((3, m.nv))
    tau = np.zeros(m.nv)
    for j in np.flatnonzero(mask):
        mujoco.mj_jac(m, data, jacp, None, hand_pts[j], int(bodies[j]))
        tau += jacp.T @ f[j]
    dq = _free_step(info, tau[info.dof_adr], np.maximum(info.kp, 1e-9))
    return _limited(info, q + dq)


def _tip_clearance(scene, data, info: _SceneInfo, root_pos, root_quat, q, target: float):
    """Clearance of the fingers' last two links at ``q`` (``target`` when there are none), with
    their distances and closest points (``_collider_distances``, out to ``target`` + 1 cm)."""
    place_hand(scene, data, root_pos, root_quat, q)
    dist, hand_pt, obj_pt = _collider_distances(scene, data, info, target + 0.01, which=info.tip_collider)
    d_tip = dist[info.tip_collider]
    return (float(d_tip.min()) if len(d_tip) else target), dist, hand_pt, obj_pt


def _pregrasp(scene, data, info: _SceneInfo, root_pos, root_quat, q, config) -> tuple[np.ndarray, float]:
    """Open the fingers along J^T n until the colliders of every finger's last two links are
    ``pregrasp_clearance`` clear (links near the palm cannot get 4 cm away without moving the
    root, which the grasp record shares between pregrasp and grasp), or the joints stop."""
    m = scene.model
    target = config.pregrasp_clearance
    q = q.copy()
    jacp = np.zeros((3, m.nv))
    best_q, best_clear = q.copy(), -np.inf
    # Every iterate is measured, the last step's too, and the clearest one is returned with its own
    # clearance: a step is a linearised jump (rad) that can land a link inside the object.
    for it in range(config.pregrasp_iterations + 1):
        clear, dist, hand_pt, obj_pt = _tip_clearance(scene, data, info, root_pos, root_quat, q, target)
        if clear > best_clear:
            best_q, best_clear = q.copy(), clear
        if clear >= target or it == config.pregrasp_iterations:
            break
        dq = np.zeros(m.nv)
        for i in np.flatnonzero(info.tip_collider & (dist < target)):
            away = hand_pt[i] - obj_pt[i]
            norm = np.linalg.norm(away)
            if norm < 1e-9 or dist[i] < 0:
                away = object_normals(scene.obj, obj_pt[i][None], scene.scale)[0]
                norm = 1.0
            away = away / norm
            mujoco.mj_jac(m, data, jacp, None, hand_pt[i], int(info.collider_body[i]))
            g = jacp[:, info.dof_adr].T @ away  # hand joints only (the root is not the fingers')
            g = _free_step(info, g)  # joints the hand can move: leaders carry their coupled joints
            gg = float(g @ (jacp[:, info.dof_adr].T @ away))
            if gg > 1e-12:
                dq[info.dof_adr] += g * (target - dist[i]) / gg
        step = dq[info.dof_adr]
        if not np.any(step):
            break
        q_new = _limited(info, q + step)
        if np.allclose(q_new, q, atol=1e-6):
            break
        q = q_new
    return best_q, best_clear


# Fractions of a finger's opening tried, widest first, when its approach path cuts the object.
APPROACH_OPENINGS = (1.0, 0.75, 0.5, 0.35, 0.25, 0.15, 0.1, 0.05, 0.0)


def _clear_approach(scene, data, info: _SceneInfo, root_pos, root_quat, grasp_q, pregrasp_q, clearance: float,
                    config) -> tuple[np.ndarray, float]:
    """Shrink each finger's opening until its straight joint path to the grasp stays out of the object.

    The opening is a per-link jump away from the object, but the test closes the fingers along
    the straight line between the two joint vectors, and a thumb thrown from one joint limit to
    another sweeps its tip through the object on the way (docs/architecture.md, tuning notes). At
    ``approach_checks`` points of the path, every collider of a finger must stay no deeper than
    at the grasp (or 0) less ``approach_cut_depth`` (1 mm); a finger that fails tries
    ``APPROACH_OPENINGS`` of its opening in turn (0 = it starts at the grasp). Fingers are
    independent chains, so all of them are checked at once. A cut-back finger whose start is
    then inside the object (a grasp may penetrate 1 mm) would push the free object alone before
    the others close: it starts ``approach_backoff`` clear instead, opened from the grasp along
    J^T n (a short, straight path). Returns the pregrasp and its last-two-link clearance
    (``clearance``, that of ``pregrasp_q``, when no finger changed).
    """
    fingers = np.unique(info.joint_group[info.joint_group >= 0])
    watched = np.isin(info.collider_group, fingers)
    place_hand(scene, data, root_pos, root_quat, grasp_q)
    at_grasp, _, _ = _collider_distances(scene, data, info, 0.01, which=watched)
    floor = np.minimum(at_grasp, 0.0) - config.approach_cut_depth
    opening = np.ones(len(info.group_names))  # per contact group; joints of no finger stay opened

    def opened() -> np.ndarray:
        share = np.where(info.joint_group >= 0, opening[info.joint_group], 1.0)
        return grasp_q + share * (pregrasp_q - grasp_q)

    pending = np.isin(np.arange(len(info.group_names)), fingers)
    fractions = np.arange(config.approach_checks) / config.approach_checks  # 0 = pregrasp, grasp excluded
    for scale in APPROACH_OPENINGS:
        if not pending.any():
            break
        opening[pending] = scale
        if scale == 0.0:
            break  # at the grasp already: nothing left to sweep
        q_open = opened()
        check = np.isin(info.collider_group, np.flatnonzero(pending))
        cuts = np.zeros(len(info.group_names), bool)
        for a in fractions:
            place_hand(scene, data, root_pos, root_quat, q_open + a * (grasp_q - q_open))
            dist, _, _ = _collider_distances(scene, data, info, 0.01, which=check)
            cuts[info.collider_group[check & (dist < floor)]] = True
            if np.all(cuts[pending]):
                break
        pending &= cuts
    if np.all(opening == 1.0):
        return pregrasp_q, clearance
    q = opened()
    if config.approach_backoff > 0:
        place_hand(scene, data, root_pos, root_quat, q)
        at_start, _, _ = _collider_distances(scene, data, info, 0.01, which=watched)
        inside = np.unique(info.collider_group[watched & (at_start < 0)])
        inside = inside[opening[inside] < 1.0]
        if len(inside):
            backed, _ = _pregrasp(scene, data, info, root_pos, root_quat, grasp_q,
                                  config.model_copy(update={"pregrasp_clearance": config.approach_backoff}))
            joints = np.isin(info.joint_group, inside)
            q[joints] = backed[joints]
    return q, _tip_clearance(scene, data, info, root_pos, root_quat, q, config.pregrasp_clearance)[0]
