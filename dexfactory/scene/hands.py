"""Robot hands: an MJCF plus ``hand.yaml`` (joint order, limits, fingers, actuators, tactile pads).

``load_hand("allegro")`` reads ``scenes/hands/allegro/``, checks the YAML against the compiled
MJCF (joints, ranges, bodies, sites, actuator order) and returns a frozen :class:`Hand`. Every
later stage indexes joint vectors in ``hand.yaml`` order, so the checks run once, here, with
messages naming the file and field at fault.

``load_hand("menagerie:wonik_allegro")`` (optionally ``menagerie:<name>/<entry>``) loads a MuJoCo
Menagerie model through the ``mujoco-menagerie`` package, but only from assets already on disk
(its cache or ``MENAGERIE_ROOT``); it never downloads.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path
import mujoco
import numpy as np
import pydantic
from pydantic import BaseModel, ConfigDict, Field

from dexfactory.errors import AssetError, ConfigError, DataError, UnknownNameError
from dexfactory.resources import resolve, tree
from dexfactory.yamlconfig import load_model

HAND_YAML = "hand.yaml"
MENAGERIE_PREFIX = "menagerie:"
# Tolerance between hand.yaml limits and MJCF joint ranges: both are written with 3-4 decimals.
LIMIT_TOLERANCE = 1e-4

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


# ----------------------------------------------------------------------------- config models


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class PalmFrame(_Strict):
    """Grasp frame in the root-body frame; +z points out of the palm (approach direction)."""

    pos: Vec3 = (0.0, 0.0, 0.0)
    quat: Quat = (1.0, 0.0, 0.0, 0.0)


class ServoGains(_Strict):
    """One joint's servo gains; a field left out keeps the hand-wide value."""

    kp: float | None = Field(default=None, gt=0)
    kv: float | None = Field(default=None, ge=0)
    forcerange: float | None = Field(default=None, gt=0, description="symmetric torque limit, N m")


class ActuatorConfig(_Strict):
    """Gains of the per-joint position servos (applied to the spec by :meth:`Hand.spec`).

    ``per_joint`` overrides the hand-wide gains joint by joint, so a hand whose servos differ
    (a wrist stronger than the fingers) keeps them.
    """

    kp: float = Field(gt=0)
    kv: float = Field(default=0.0, ge=0)
    forcerange: float = Field(gt=0, description="symmetric torque limit, N m")
    per_joint: dict[str, ServoGains] = Field(default_factory=dict)
    squeeze_force: float | None = Field(
        default=None, gt=0, description="N: stage 2's squeeze for this hand (the strongest QP contact force), used where "
        "the job config leaves refine.squeeze_normal_force unset; None = the job's default")

    def gains(self, joint: str) -> tuple[float, float, float]:
        """``(kp, kv, forcerange)`` of one joint: its ``per_joint`` entry over the hand-wide values."""
        own = self.per_joint.get(joint, ServoGains())
        return (own.kp if own.kp is not None else self.kp, own.kv if own.kv is not None else self.kv,
                own.forcerange if own.forcerange is not None else self.forcerange)


class JointLimit(_Strict):
    name: str
    lower: float
    upper: float

    @pydantic.model_validator(mode="after")
    def _ordered(self) -> "JointLimit":
        if not self.lower < self.upper:
            raise ValueError(f"joint {self.name!r}: lower ({self.lower}) must be < upper ({self.upper})")
        return self


class Coupling(_Strict):
    """A joint that follows another: ``q[joint] = ratio * q[follows] + offset`` (e.g. Shadow J1 = J2).

    The MJCF must model it (an equality ``<joint joint1=joint joint2=follows>`` with the same
    polynomial); joint vectors still hold both joints.
    """

    joint: str
    follows: str
    ratio: float = 1.0
    offset: float = 0.0


class HeldJoint(_Strict):
    """A joint held at ``value`` for synthesis and simulation (:meth:`Hand.spec` adds an equality)."""

    name: str
    value: float = 0.0


class FingerConfig(_Strict):
    joints: list[str]
    contact_bodies: list[str] = Field(min_length=1)
    tip_site: str


class Normalization(_Strict):
    """Joint-position bounds mapped to [-1, 1] (episode/dataset normalisation)."""

    lower: list[float]
    upper: list[float]


class TactileSensorConfig(_Strict):
    """A fingertip pad: origin at the pad centre on its surface, +z the outward normal."""

    finger: str
    body: str
    pos: Vec3
    quat: Quat = (1.0, 0.0, 0.0, 0.0)
    size: tuple[float, float] = Field(description="pad extent along pad x and y, m")
    thickness: float = Field(default=0.003, gt=0)

    @pydantic.field_validator("size")
    @classmethod
    def _positive(cls, v: tuple[float, float]) -> tuple[float, float]:
        if min(v) <= 0:
            raise ValueError("both pad sizes must be > 0")
        return v


class HandConfig(_Strict):
    """Schema of ``hand.yaml`` (see docs/architecture.md, "Hands")."""

    name: str
    mjcf: str
    root_body: str = "palm"
    safety_margin_deg: float = Field(default=5.0, ge=0, lt=90)
    palm_frame: PalmFrame = PalmFrame()
    actuator: ActuatorConfig
    joints: list[JointLimit] = Field(min_length=1)
    fingers: dict[str, FingerConfig] = Field(default_factory=dict)
    palm_contact_bodies: list[str] = Field(default_factory=list)
    normalization: Normalization | None = None
    tactile_sensors: list[TactileSensorConfig] = Field(default_factory=list)
    couplings: list[Coupling] = Field(default_factory=list)
    held_joints: list[HeldJoint] = Field(default_factory=list)

    @pydantic.model_validator(mode="after")
    def _consistent(self) -> "HandConfig":
        names = [j.name for j in self.joints]
        dupes = sorted({n for n in names if names.count(n) > 1})
        if dupes:
            raise ValueError(f"duplicate joint names: {dupes}")
        unknown = sorted(set(self.actuator.per_joint) - set(names))
        if unknown:
            raise ValueError(f"actuator.per_joint: {unknown} are not in 'joints'")
        limits = {j.name: j for j in self.joints}
        followers = [c.joint for c in self.couplings]
        for i, c in enumerate(self.couplings):
            bad = [n for n in (c.joint, c.follows) if n not in limits]
            if bad:
                raise ValueError(f"couplings.{i}: {bad} are not in 'joints'")
            if c.follows in followers:
                raise ValueError(f"couplings.{i}: {c.follows!r} follows another joint itself; couple to its leader")
        if len(set(followers)) != len(followers):
            raise ValueError("couplings: a joint follows two joints")
        for i, h in enumerate(self.held_joints):
            if h.name not in limits:
                raise ValueError(f"held_joints.{i}: {h.name!r} is not in 'joints'")
            if not limits[h.name].lower <= h.value <= limits[h.name].upper:
                raise ValueError(f"held_joints.{i}: value {h.value} is outside {h.name}'s limits")
        margin = math.radians(self.safety_margin_deg)
        for j in self.joints:
            if j.upper - j.lower <= 2 * margin:
                raise ValueError(
                    f"joint {j.name!r}: range [{j.lower}, {j.upper}] is not wider than twice the "
                    f"safety margin ({self.safety_margin_deg} deg); lower safety_margin_deg"
                )
        for finger, cfg in self.fingers.items():
            unknown = [j for j in cfg.joints if j not in names]
            if unknown:
                raise ValueError(f"fingers.{finger}.joints: {unknown} are not in 'joints'")
        if self.normalization is not None:
            lo, hi = self.normalization.lower, self.normalization.upper
            if len(lo) != len(names) or len(hi) != len(names):
                raise ValueError(
                    f"normalization: lower/upper need {len(names)} values (one per joint), "
                    f"got {len(lo)}/{len(hi)}"
                )
            bad = [names[i] for i in range(len(names)) if not lo[i] < hi[i]]
            if bad:
                raise ValueError(f"normalization: lower must be < upper for joints {bad}")
        for i, pad in enumerate(self.tactile_sensors):
            if self.fingers and pad.finger not in self.fingers:
                raise ValueError(f"tactile_sensors.{i}.finger: {pad.finger!r} is not one of 'fingers'")
        return self


# ----------------------------------------------------------------------------- the hand


@dataclass(frozen=True, eq=False)
class Hand:
    """A loaded, checked hand. Joint vectors are in ``hand.yaml`` order (== MJCF qpos order)."""

    name: str
    root: Path
    config: HandConfig
    joint_names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    safe_lower: np.ndarray
    safe_upper: np.ndarray
    norm_lower: np.ndarray
    norm_upper: np.ndarray
    dof: int
    tip_sites: tuple[str, ...]
    tactile_sensors: tuple[TactileSensorConfig, ...]
    mjcf_path: Path
    # Our own hands take their servo gains from hand.yaml; a Menagerie model keeps its own.
    apply_actuator_gains: bool = field(default=True, repr=False)

    def spec(self) -> mujoco.MjSpec:
        """A fresh, editable spec of the hand, with the ``hand.yaml`` actuator gains applied.

        Returns:
          A new ``mujoco.MjSpec``.
        """
        spec = mujoco.MjSpec.from_file(str(self.mjcf_path))
        if self.apply_actuator_gains:
            act = self.config.actuator
            for actuator in spec.actuators:
                kp, kv, force = act.gains(actuator.target)
                actuator.set_to_position(kp=kp, kv=kv)
                actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
                actuator.forcerange = np.array([-force, force])
        for held in self.config.held_joints:
            # a joint equality without joint2 holds joint1 at polycoef[0]
            eq = spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name=f"hold_{held.name}",
                                   objtype=mujoco.mjtObj.mjOBJ_JOINT, name1=held.name)
            data = np.zeros_like(eq.data)
            data[0] = held.value
            eq.data = data
        return spec

    def constrain(self, q: np.ndarray) -> np.ndarray:
        """Joint vectors with the coupled joints set from their leaders and held joints at their values.

        What the hardware (and the MJCF's equalities) would make of a commanded pose; used where a
        pose is built without physics (templates, retargeting). A hand without couplings or held
        joints returns ``q`` unchanged.

        Args:
          q: (..., dof) joint positions, ``hand.yaml`` order.

        Returns:
          (..., dof) joint positions (a copy).
        """
        q = self._check_last_dim(q, "q").copy()
        index = {n: i for i, n in enumerate(self.joint_names)}
        for c in self.config.couplings:
            i = index[c.joint]
            q[..., i] = np.clip(c.ratio * q[..., index[c.follows]] + c.offset, self.lower[i], self.upper[i])
        for h in self.config.held_joints:
            q[..., index[h.name]] = h.value
        return q

    @property
    def free_joints(self) -> tuple[int, ...]:
        """Indices of the joints a pose may choose (neither coupled to another nor held)."""
        fixed = {c.joint for c in self.config.couplings} | {h.name for h in self.config.held_joints}
        return tuple(i for i, n in enumerate(self.joint_names) if n not in fixed)

    def free_joint_map(self) -> tuple[np.ndarray, np.ndarray]:
        """The joint vector as an affine function of the free joints: ``q = E @ q[free] + offset``.

        A free joint is itself, a coupled joint ``ratio`` times its leader plus ``offset``, a held
        joint its value (a zero row of ``E``): what :meth:`constrain` makes of a pose, before its
        clip to the joint limits. Without couplings or held joints ``E`` is the identity. The
        columns have disjoint supports, so ``Eᵀ diag(kp) E`` is diagonal.

        Returns:
          ``E`` (dof, len(free_joints)) and ``offset`` (dof,).
        """
        free = list(self.free_joints)
        index = {n: i for i, n in enumerate(self.joint_names)}
        E = np.zeros((self.dof, len(free)))
        E[free, np.arange(len(free))] = 1.0
        offset = np.zeros(self.dof)
        for c in self.config.couplings:
            E[index[c.joint], free.index(index[c.follows])] = c.ratio
            offset[index[c.joint]] = c.offset
        for h in self.config.held_joints:
            offset[index[h.name]] = h.value
        return E, offset

    def model(self) -> mujoco.MjModel:
        """The compiled hand alone (root body fixed to the world).

        Returns:
          A compiled ``mujoco.MjModel``.
        """
        return self.spec().compile()

    def contact_groups(self) -> dict[str, list[str]]:
        """Each finger's contact bodies, plus ``"palm"``: the groups a grasp's contacts must hit.

        Returns:
          dict group name -> body names.
        """
        groups = {finger: list(cfg.contact_bodies) for finger, cfg in self.config.fingers.items()}
        groups["palm"] = list(self.config.palm_contact_bodies)
        return groups

    @property
    def fingers(self) -> tuple[str, ...]:
        return tuple(self.config.fingers)

    def normalize(self, q: np.ndarray) -> np.ndarray:
        """Joint positions ``(..., dof)`` -> [-1, 1] from the normalisation bounds.

        Args:
          q: (..., dof) joint positions, ``hand.yaml`` order.

        Returns:
          (..., dof) values, -1 and 1 at the bounds.
        """
        q = self._check_last_dim(q, "q")
        return 2.0 * (q - self.norm_lower) / (self.norm_upper - self.norm_lower) - 1.0

    def denormalize(self, x: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`normalize`.

        Args:
          x: (..., dof) normalised values.

        Returns:
          (..., dof) joint positions.
        """
        x = self._check_last_dim(x, "x")
        return self.norm_lower + (x + 1.0) * 0.5 * (self.norm_upper - self.norm_lower)

    def check_joint_vectors(self, where: str, **vectors) -> None:
        """Raise one clear error if any joint-vector array does not hold this hand's dof per row.

        Args:
          where: the file (and entry) the vectors come from, for the message.
          **vectors: name -> (..., dof) array (``grasp_q=...``).

        Raises:
          DataError: naming the array, the dof it has and the dof the hand expects.
        """
        for name, values in vectors.items():
            a = np.asarray(values)
            got = a.shape[-1] if a.ndim else 0
            if got != self.dof:
                raise DataError(
                    f"{where}: {name} has {got} values per grasp, but hand {self.name!r} has {self.dof} joints "
                    f"({', '.join(self.joint_names[:2])}, ..., {self.joint_names[-1]}); give one value per joint in "
                    f"hand.yaml order, or name the hand the vectors were made for"
                )

    def _check_last_dim(self, a: np.ndarray, what: str) -> np.ndarray:
        a = np.asarray(a, dtype=np.float64)
        if a.ndim == 0 or a.shape[-1] != self.dof:
            raise DataError(
                f"hand {self.name!r}: {what} has shape {a.shape}; the last axis must be the {self.dof} "
                f"joints in hand.yaml order ({', '.join(self.joint_names[:3])}, ...)"
            )
        return a


def hand_identity(hand: Hand) -> dict:
    """What names a hand wherever a job's files are read: its name, the absolute path of its
    ``hand.yaml`` (or, for a Menagerie model, its MJCF) and a sha256 over that file and the MJCF.

    Args:
      hand: the hand.

    Returns:
      ``{"name", "path", "sha256"}`` (JSON-able; a job's manifest keeps it under ``state.hand``).
    """
    yaml_path = Path(hand.root) / HAND_YAML
    files = [yaml_path] if yaml_path.is_file() and hand.apply_actuator_gains else []
    files.append(Path(hand.mjcf_path))
    digest = hashlib.sha256()
    for f in files:
        digest.update(f.read_bytes())
    return {"name": hand.name, "path": str(files[0].resolve()), "sha256": digest.hexdigest()}


def load_job_hand(identity: dict, where: str) -> Hand:
    """The hand a job recorded with :func:`hand_identity`, from its recorded path (not the working
    directory), checked against the recorded hash.

    Args:
      identity: ``{"name", "path", "sha256"}``.
      where: the manifest it comes from, for the message.

    Returns:
      The hand.

    Raises:
      DataError: the recorded file is gone or its content changed since the job ran.
    """
    path = Path(identity["path"])
    if not path.is_file():
        raise DataError(f"{where}: the job's hand {identity['name']!r} was {path}, which no longer exists; "
                        "put the hand back there (or re-run the job with the hand where it is now)")
    hand = load_hand(path) if path.name == HAND_YAML else load_hand(identity["name"])
    now = hand_identity(hand)
    if now["sha256"] != identity["sha256"]:
        raise DataError(f"{where}: the job's hand {identity['name']!r} ({path}) changed since the job ran "
                        f"(sha256 {identity['sha256'][:12]}... then, {now['sha256'][:12]}... now: its hand.yaml or "
                        "MJCF was edited); restore it, or re-run the job with the hand as it is now")
    return hand


def list_hands() -> list[str]:
    """Names of the hands shipped in ``scenes/hands/`` (directories holding a ``hand.yaml``).

    Returns:
      Sorted hand names.
    """
    base = tree("scenes") / "hands"
    return sorted(p.name for p in base.iterdir() if (p / HAND_YAML).is_file()) if base.is_dir() else []


def load_hand(name_or_path: str | Path) -> Hand:
    """Load a hand by name (``"allegro"``), directory or ``hand.yaml`` path, or ``"menagerie:<name>"``.

    Args:
      name_or_path: a shipped hand's name, a directory or ``hand.yaml`` path, or ``"menagerie:<name>"``.

    Returns:
      The :class:`Hand` (cached per file).

    Raises:
      UnknownNameError: no such hand; ConfigError: ``hand.yaml`` is invalid (file and field named).
    """
    if isinstance(name_or_path, str) and name_or_path.startswith(MENAGERIE_PREFIX):
        return _load_menagerie(name_or_path[len(MENAGERIE_PREFIX):])
    try:
        path = resolve("scenes", name_or_path, subdir="hands", suffix="")
    except UnknownNameError:
        raise UnknownNameError(
            f"unknown hand {str(name_or_path)!r}; known hands: {', '.join(list_hands()) or 'none'}. "
            f"Pass one of these, a directory holding {HAND_YAML}, a {HAND_YAML} path, "
            f"or 'menagerie:<name>'."
        ) from None
    yaml_path = path / HAND_YAML if path.is_dir() else path
    if not yaml_path.is_file():
        raise AssetError(f"{path}: no {HAND_YAML} found; a hand directory needs one (see docs/architecture.md)")
    config = load_model(yaml_path, HandConfig)
    mjcf_path = (yaml_path.parent / config.mjcf).resolve()
    if not mjcf_path.is_file():
        raise AssetError(f"{yaml_path}: field 'mjcf': {mjcf_path} does not exist; fix the file name")
    model = _compile(mjcf_path, f"{yaml_path}: field 'mjcf' ({mjcf_path})")
    _check_against_model(config, model, str(yaml_path))
    return _make_hand(config, yaml_path.parent, mjcf_path, apply_actuator_gains=True)


# ----------------------------------------------------------------------------- internals


def _compile(mjcf_path: Path, where: str) -> mujoco.MjModel:
    try:
        return mujoco.MjSpec.from_file(str(mjcf_path)).compile()
    except Exception as exc:  # mujoco raises ValueError (parse) or its own errors (compile)
        raise AssetError(f"{where}: the MJCF does not load or compile: {exc}; fix the MJCF") from exc


def _names(model: mujoco.MjModel, obj: mujoco.mjtObj, count: int) -> list[str]:
    return [mujoco.mj_id2name(model, obj, i) or "" for i in range(count)]


def _hand_joint_ids(model: mujoco.MjModel) -> list[int]:
    """Hinge and slide joints (free/ball joints are never hand DoF)."""
    keep = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
    return [j for j in range(model.njnt) if int(model.jnt_type[j]) in keep]


def _check_against_model(config: HandConfig, model: mujoco.MjModel, source: str) -> None:
    """Every name and range in ``hand.yaml`` must agree with the compiled MJCF."""
    bodies = set(_names(model, mujoco.mjtObj.mjOBJ_BODY, model.nbody))
    sites = set(_names(model, mujoco.mjtObj.mjOBJ_SITE, model.nsite))

    root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, config.root_body)
    if root < 0:
        raise AssetError(f"{source}: field 'root_body': body {config.root_body!r} is not in the MJCF")
    if model.body_parentid[root] != 0 or model.body_jntnum[root] != 0:
        raise AssetError(
            f"{source}: field 'root_body': {config.root_body!r} must be a child of the world with no "
            f"joint (the scene assembly makes it mocap); remove its joint in the MJCF"
        )

    jids = _hand_joint_ids(model)
    mjcf_joints = [model.joint(j).name for j in jids]
    yaml_joints = [j.name for j in config.joints]
    missing = [n for n in yaml_joints if n not in mjcf_joints]
    if missing:
        raise AssetError(f"{source}: field 'joints': {missing} are not joints of the MJCF (it has {mjcf_joints})")
    extra = [n for n in mjcf_joints if n not in yaml_joints]
    if extra:
        raise AssetError(f"{source}: field 'joints': the MJCF joints {extra} are missing from hand.yaml; add them")
    if mjcf_joints != yaml_joints:
        raise AssetError(
            f"{source}: field 'joints': order {yaml_joints} differs from the MJCF order {mjcf_joints}; "
            f"joint vectors are qpos-ordered, so list them in MJCF order"
        )

    for i, (jid, limit) in enumerate(zip(jids, config.joints)):
        if not model.jnt_limited[jid]:
            raise AssetError(f"{source}: joint {limit.name!r} has no range in the MJCF; give it range=")
        lo, hi = model.jnt_range[jid]
        if abs(lo - limit.lower) > LIMIT_TOLERANCE or abs(hi - limit.upper) > LIMIT_TOLERANCE:
            raise ConfigError(
                f"{source}: field 'joints.{i}' ({limit.name}): limits [{limit.lower}, {limit.upper}] "
                f"disagree with the MJCF range [{lo:.4f}, {hi:.4f}]; make them equal"
            )

    for finger, cfg in config.fingers.items():
        for body in cfg.contact_bodies:
            if body not in bodies:
                raise AssetError(
                    f"{source}: field 'fingers.{finger}.contact_bodies': body {body!r} is not in the MJCF"
                )
        if cfg.tip_site not in sites:
            raise AssetError(f"{source}: field 'fingers.{finger}.tip_site': site {cfg.tip_site!r} is not in the MJCF")
    for body in config.palm_contact_bodies:
        if body not in bodies:
            raise AssetError(f"{source}: field 'palm_contact_bodies': body {body!r} is not in the MJCF")
    for i, pad in enumerate(config.tactile_sensors):
        if pad.body not in bodies:
            raise AssetError(f"{source}: field 'tactile_sensors.{i}.body': body {pad.body!r} is not in the MJCF")

    _check_couplings(config, model, source)

    if model.nu != len(yaml_joints):
        raise AssetError(
            f"{source}: the MJCF has {model.nu} actuators; it needs one position actuator per joint "
            f"({len(yaml_joints)}) in hand.yaml joint order"
        )
    for a in range(model.nu):
        target = model.joint(model.actuator_trnid[a, 0]).name if int(model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT) else None
        if target != yaml_joints[a]:
            raise AssetError(
                f"{source}: actuator {a} ({model.actuator(a).name!r}) drives {target!r}, expected "
                f"{yaml_joints[a]!r}: actuators must follow hand.yaml joint order"
            )


def joint_equalities(model: mujoco.MjModel) -> list[tuple[str, str | None, np.ndarray]]:
    """The MJCF's joint equalities as ``(joint1, joint2 or None, polycoef)``.

    Args:
      model: a compiled hand model.

    Returns:
      One tuple per ``<equality><joint>``; ``joint1 = polycoef(joint2)`` (a constant without joint2).
    """
    out = []
    for e in range(model.neq):
        if int(model.eq_type[e]) != int(mujoco.mjtEq.mjEQ_JOINT):
            continue
        j1, j2 = int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
        out.append((model.joint(j1).name, model.joint(j2).name if j2 >= 0 else None, model.eq_data[e, :5].copy()))
    return out


def _check_couplings(config: HandConfig, model: mujoco.MjModel, source: str) -> None:
    """hand.yaml's couplings and the MJCF's joint equalities must describe the same constraints."""
    eqs = {(j1, j2): coef for j1, j2, coef in joint_equalities(model) if j2 is not None}
    declared = set()
    for i, c in enumerate(config.couplings):
        coef = eqs.get((c.joint, c.follows))
        if coef is None:
            raise AssetError(
                f"{source}: field 'couplings.{i}': the MJCF has no equality coupling {c.joint} to {c.follows}; add "
                f'<equality><joint joint1="{c.joint}" joint2="{c.follows}" polycoef="{c.offset} {c.ratio} 0 0 0"/>'
            )
        if abs(coef[0] - c.offset) > LIMIT_TOLERANCE or abs(coef[1] - c.ratio) > LIMIT_TOLERANCE or np.any(np.abs(coef[2:]) > 0):
            raise ConfigError(
                f"{source}: field 'couplings.{i}': ratio {c.ratio} / offset {c.offset} disagree with the MJCF "
                f"equality's polycoef {list(np.round(coef, 4))} (only linear couplings are supported); make them equal"
            )
        declared.add((c.joint, c.follows))
    undeclared = sorted(set(eqs) - declared)
    if undeclared:
        raise AssetError(
            f"{source}: field 'couplings': the MJCF couples {', '.join(f'{a} to {b}' for a, b in undeclared)} "
            f"with equalities that hand.yaml does not declare; add them to 'couplings' (joint, follows, ratio)"
        )


def _make_hand(config: HandConfig, root: Path, mjcf_path: Path, *, apply_actuator_gains: bool) -> Hand:
    def frozen(values) -> np.ndarray:
        a = np.array(values, dtype=np.float64)
        a.setflags(write=False)
        return a

    lower = frozen([j.lower for j in config.joints])
    upper = frozen([j.upper for j in config.joints])
    margin = math.radians(config.safety_margin_deg)
    norm = config.normalization
    return Hand(
        name=config.name,
        root=root,
        config=config,
        joint_names=tuple(j.name for j in config.joints),
        lower=lower,
        upper=upper,
        safe_lower=frozen(lower + margin),
        safe_upper=frozen(upper - margin),
        norm_lower=frozen(norm.lower) if norm else lower,
        norm_upper=frozen(norm.upper) if norm else upper,
        dof=len(config.joints),
        tip_sites=tuple(f.tip_site for f in config.fingers.values()),
        tactile_sensors=tuple(config.tactile_sensors),
        mjcf_path=mjcf_path,
        apply_actuator_gains=apply_actuator_gains,
    )


def _load_menagerie(ref: str) -> Hand:
    """``<name>`` or ``<name>/<entry>`` from local Menagerie assets only (never downloads)."""
    name, _, entry = ref.partition("/")
    fix = (
        "set MENAGERIE_ROOT to a local mujoco_menagerie checkout, or run "
        f"`python -c \"import mujoco_menagerie as mm; mm.prefetch(['{name}'])\"` on a machine with "
        "internet and copy its cache (MENAGERIE_CACHE_DIR) here"
    )
    try:
        import mujoco_menagerie as mm
    except ImportError:
        raise AssetError(
            f"'menagerie:{ref}' needs the mujoco-menagerie package: pip install 'dexfactory[menagerie]'"
        ) from None
    try:
        robot = mm.get(name)
    except mm.MenagerieError:
        raise UnknownNameError(
            f"'menagerie:{ref}': {name!r} is not a Menagerie robot; hands there include "
            f"{', '.join(n for n in mm.names() if 'hand' in n or 'allegro' in n)}"
        ) from None
    entry = entry or ("right_hand" if "right_hand" in robot.entry_names else robot.default_model)
    if entry not in robot.entry_names:
        raise UnknownNameError(f"'menagerie:{ref}': entry {entry!r} unknown; choose one of {robot.entry_names}")
    cache = mm.Cache()
    if cache.root is not None:
        local = cache.root / robot.name
        if not local.is_dir():
            raise AssetError(f"'menagerie:{ref}': {local} does not exist (MENAGERIE_ROOT={cache.root}); {fix}")
        xml = local / robot.entry(entry).file
    elif cache.is_cached(robot):
        xml = cache.model_path(robot) / robot.entry(entry).file
    else:
        raise AssetError(
            f"'menagerie:{ref}': the Menagerie assets for {name!r} are not on this machine "
            f"(not in the cache {cache.dir} and MENAGERIE_ROOT is unset), and dexfactory never "
            f"downloads at run time; {fix}"
        )
    if not xml.is_file():
        raise AssetError(f"'menagerie:{ref}': {xml} is missing; {fix}")
    model = _compile(xml, f"'menagerie:{ref}' ({xml})")
    config = _config_from_model(model, f"menagerie_{name}", str(xml))
    _check_against_model(config, model, str(xml))
    return _make_hand(config, xml.parent, xml, apply_actuator_gains=False)


def _config_from_model(model: mujoco.MjModel, name: str, source: str) -> HandConfig:
    """A HandConfig read off a third-party model: joints/limits/actuators from it, no fingers."""
    roots = [b for b in range(1, model.nbody) if model.body_parentid[b] == 0]
    if len(roots) != 1:
        raise AssetError(f"{source}: expected one root body under the world, found {len(roots)}")
    jids = _hand_joint_ids(model)
    if not jids or any(not model.jnt_limited[j] for j in jids):
        raise AssetError(f"{source}: every hand joint needs a range; this model has unlimited joints")
    kp = float(model.actuator_gainprm[0, 0]) if model.nu else 1.0
    force = float(np.max(np.abs(model.actuator_forcerange))) if model.nu else 0.0
    try:
        return HandConfig(
            name=name,
            mjcf=source,
            root_body=model.body(roots[0]).name,
            actuator=ActuatorConfig(kp=kp if kp > 0 else 1.0, forcerange=force if force > 0 else 3.0),
            joints=[
                JointLimit(name=model.joint(j).name, lower=float(model.jnt_range[j, 0]), upper=float(model.jnt_range[j, 1]))
                for j in jids
            ],
            palm_contact_bodies=[model.body(roots[0]).name],
        )
    except pydantic.ValidationError as exc:
        raise AssetError(f"{source}: cannot describe this model as a hand: {exc}") from exc


__all__ = [
    "ActuatorConfig",
    "Coupling",
    "HeldJoint",
    "ServoGains",
    "joint_equalities",
    "hand_identity",
    "load_job_hand",
    "FingerConfig",
    "Hand",
    "HandConfig",
    "JointLimit",
    "Normalization",
    "PalmFrame",
    "TactileSensorConfig",
    "list_hands",
    "load_hand",
]
