"""What an engine executes: a schedule of phases over a batch of worlds, and its results.

The schedule and the metrics computed from its records are written once; each engine
(``cpu`` on ``mujoco.batch``, ``mjx`` on JAX) only executes it.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from typing import Protocol

import mujoco
import numpy as np

from dexfactory.randomize import WorldParams


@dataclass(frozen=True)
class Phase:
    """``steps`` physics steps with constant inputs, except ``ctrl`` which ramps linearly.

    ``ctrl`` (W, nu) is the target reached at the phase's last step, interpolated from the
    previous target; ``None`` holds it. ``object_force`` (W, 3) is a world-frame force at the
    object's centre of mass; ``xfrc`` (W, nbody, 6) overrides all of ``xfrc_applied``.
    ``mocap_pos`` (W, nmocap, 3) ramps the mocap (hand root) positions like ``ctrl`` (the lift).
    ``record_every`` = k records every k steps; 0 records only the last step.
    """

    name: str
    steps: int
    ctrl: np.ndarray | None = None
    mocap_pos: np.ndarray | None = None
    object_force: np.ndarray | None = None
    xfrc: np.ndarray | None = None
    record_every: int = 0

    def __post_init__(self):
        if self.steps <= 0:
            raise ValueError(f"phase {self.name!r}: steps must be positive, got {self.steps}")
        if self.record_every and self.steps % self.record_every:
            raise ValueError(f"phase {self.name!r}: steps ({self.steps}) must be a multiple of record_every ({self.record_every})")

    @property
    def chunk(self) -> int:
        return self.record_every or self.steps

    @property
    def n_records(self) -> int:
        return self.steps // self.chunk


class LoopRule(Protocol):
    """What a :class:`Loop` runs between its blocks: one formula, written once with an array
    module ``xp`` (``numpy`` on the cpu engine, ``jax.numpy`` traced inside the mjx engine's
    compiled loop), so both engines compute the same thing and the mjx loop never leaves the
    device. A rule must be hashable (a frozen dataclass of plain values): it is part of the
    compiled program's key, its per-world arrays are the loop's ``inputs``.

    Attributes:
      reads: the Data fields (per world) the rule reads, e.g. ``("qpos", "xpos", "xquat")``.
      writes: the inputs it sets for the next block, a subset of ``ctrl``, ``mocap_pos``,
        ``qpos``, ``xfrc`` (a field it does not write keeps its value; ``xfrc`` not written is 0).
    """

    reads: tuple[str, ...]
    writes: tuple[str, ...]

    def __call__(self, xp, k, data: dict, inputs: dict, carry: dict) -> tuple[dict, dict]:
        """The inputs of block ``k`` from the state block ``k - 1`` ended in.

        Args:
          xp: ``numpy`` or ``jax.numpy``.
          k: the block index (an int, or a traced scalar on mjx).
          data: ``reads`` fields, (W, ...) each.
          inputs: the loop's per-world constants.
          carry: per-world values the rule keeps across blocks.

        Returns:
          ``(writes, carry)``: the ``writes`` fields (W, ...) and the new carry (same shapes).
        """
        ...


@dataclass(frozen=True)
class Loop:
    """``iterations`` blocks of ``steps`` physics steps; before each, ``rule`` sets the block's
    inputs (controls, mocap, joint positions, applied wrenches) from the state the previous
    block ended in. A feedback controller as one engine call: the mjx engine compiles the
    whole loop, so it costs no host round trip per block. Records once, at its end; the final
    ``carry`` comes back in ``Rollout.carry``.

    Attributes:
      name: for errors and ``record_phase``.
      iterations: blocks.
      steps: physics steps per block.
      rule: the :class:`LoopRule`.
      inputs: per-world constants of the rule, (W, ...) each.
      carry: per-world state of the rule, (W, ...) each.
    """

    name: str
    iterations: int
    steps: int
    rule: LoopRule
    inputs: dict = field(default_factory=dict)
    carry: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.iterations <= 0 or self.steps <= 0:
            raise ValueError(f"loop {self.name!r}: iterations and steps must be positive, got "
                             f"{self.iterations} x {self.steps}")
        unknown = set(self.rule.writes) - {"ctrl", "mocap_pos", "qpos", "xfrc"}
        if unknown:
            raise ValueError(f"loop {self.name!r}: a rule writes only ctrl, mocap_pos, qpos, xfrc; got {sorted(unknown)}")

    @property
    def total_steps(self) -> int:
        return self.iterations * self.steps

    @property
    def n_records(self) -> int:
        return 1

    def take(self, rows) -> "Loop":
        """The loop over worlds ``rows`` (padding, reruns).

        Args:
          rows: (K,) world indices.

        Returns:
          A :class:`Loop` of K worlds.
        """
        return replace(self, inputs={k: np.asarray(v)[rows] for k, v in self.inputs.items()},
                       carry={k: np.asarray(v)[rows] for k, v in self.carry.items()})


def phase_steps(phase) -> int:
    """Physics steps of a :class:`Phase` or :class:`Loop`.

    Args:
      phase: either.

    Returns:
      Steps per world.
    """
    return phase.total_steps if isinstance(phase, Loop) else phase.steps


@dataclass(frozen=True)
class Schedule:
    phases: tuple  # Phase | Loop

    @property
    def total_steps(self) -> int:
        return sum(phase_steps(p) for p in self.phases)

    @property
    def record_phase(self) -> list[str]:
        return [p.name for p in self.phases for _ in range(p.n_records)]


@dataclass(frozen=True)
class State:
    """The state of W worlds between schedules (what forking copies)."""

    qpos: np.ndarray  # (W, nq)
    qvel: np.ndarray  # (W, nv)
    act: np.ndarray  # (W, na)
    ctrl: np.ndarray  # (W, nu) current targets
    mocap_pos: np.ndarray  # (W, nmocap, 3)
    mocap_quat: np.ndarray  # (W, nmocap, 4)

    @property
    def n_worlds(self) -> int:
        return int(self.qpos.shape[0])

    def take(self, index) -> "State":
        """Rows ``index`` (an index array), e.g. to keep surviving worlds.

        Args:
          index: (K,) world indices.

        Returns:
          A :class:`State` of K worlds.
        """
        return State(**{f.name: getattr(self, f.name)[index] for f in fields(self)})

    def repeat(self, k: int) -> "State":
        """Each world repeated k times consecutively: world i -> rows i*k .. i*k+k-1.

        Args:
          k: copies per world.

        Returns:
          A :class:`State` of W * k worlds.
        """
        return self.take(np.repeat(np.arange(self.n_worlds), k))

    @staticmethod
    def initial(
        model: mujoco.MjModel,
        qpos: np.ndarray,
        ctrl: np.ndarray,
        mocap_pos: np.ndarray | None = None,
        mocap_quat: np.ndarray | None = None,
    ) -> "State":
        """A state at rest: ``qpos`` (W, nq), ``ctrl`` (W, nu), mocap poses (W, nmocap, 3|4).

        A free body welded to a mocap body (the assembled hand's root) starts at its mocap
        pose, whatever ``qpos`` says, so the weld starts relaxed.

        Args:
          model: the compiled model.
          qpos: (W, nq) positions.
          ctrl: (W, nu) or (nu,) controls.
          mocap_pos: (W, nmocap, 3) mocap positions (default: the model's).
          mocap_quat: (W, nmocap, 4) mocap orientations (default: the model's).

        Returns:
          A :class:`State` with zero velocities.
        """
        qpos = np.atleast_2d(np.asarray(qpos, dtype=float)).copy()
        w = qpos.shape[0]
        if mocap_pos is None:
            mocap_pos = np.tile(model.body_pos[model.body_mocapid >= 0][None], (w, 1, 1))
        if mocap_quat is None:
            mocap_quat = np.tile(model.body_quat[model.body_mocapid >= 0][None], (w, 1, 1))
        mocap_pos = np.asarray(mocap_pos, dtype=float).reshape(w, model.nmocap, 3)
        mocap_quat = np.asarray(mocap_quat, dtype=float).reshape(w, model.nmocap, 4)
        for mocap_id, qadr in _welded_free_roots(model):
            qpos[:, qadr : qadr + 3] = mocap_pos[:, mocap_id]
            qpos[:, qadr + 3 : qadr + 7] = mocap_quat[:, mocap_id]
        return State(
            qpos=qpos,
            qvel=np.zeros((w, model.nv)),
            act=np.zeros((w, model.na)),
            ctrl=np.broadcast_to(np.asarray(ctrl, dtype=float), (w, model.nu)).copy(),
            mocap_pos=mocap_pos.copy(),
            mocap_quat=mocap_quat.copy(),
        )


def _welded_free_roots(model: mujoco.MjModel) -> list[tuple[int, int]]:
    """(mocap id, qpos address) of each free-jointed body welded to a mocap body."""
    out = []
    for e in range(model.neq):
        if model.eq_type[e] != mujoco.mjtEq.mjEQ_WELD or model.eq_objtype[e] != mujoco.mjtObj.mjOBJ_BODY:
            continue
        mocap_body, body = int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
        if model.body_mocapid[mocap_body] < 0 or model.body_jntnum[body] != 1:
            continue
        jnt = model.body_jntadr[body]
        if model.jnt_type[jnt] == mujoco.mjtJoint.mjJNT_FREE:
            out.append((int(model.body_mocapid[mocap_body]), int(model.jnt_qposadr[jnt])))
    return out


@dataclass
class Rollout:
    """What a run returns: records (W, R, ...) per field, the end state, and failed worlds."""

    records: dict[str, np.ndarray]
    record_phase: list[str]
    final: State
    diverged: np.ndarray  # (W,) bool
    steps: int = 0  # physics steps per world executed
    info: dict = field(default_factory=dict)
    carry: dict = field(default_factory=dict)  # a Loop's final carry (W, ...) per name


def world_fields(scene, params: WorldParams | None) -> dict[str, np.ndarray]:
    """Per-world model fields (W, ...) that realise ``params`` on ``scene``'s model.

    Both engines apply exactly these arrays, so a world's physics is the same on either.
    Object scale is geometry: the caller builds the scene at that scale (see
    ``dexfactory.validate``), so it is not a field here.

    Args:
      scene: the assembled scene.
      params: per-world parameters (None: no fields).

    Returns:
      dict model field name -> (W, ...) values.
    """
    if params is None:
        return {}
    m = scene.model
    w = params.n_worlds
    # A scene set's worlds each hold one member: its geometry rows, and its nominal values
    # under the randomisation below (every other field is the same for all members).
    member_fields = getattr(scene, "member_fields", {})
    member = np.asarray(params.object_member, dtype=int)
    out: dict[str, np.ndarray] = {k: v[member] for k, v in member_fields.items()}

    def nominal(name):
        return out[name].copy() if name in out else np.tile(getattr(m, name)[None], (w,) + (1,) * getattr(m, name).ndim)

    friction = np.tile(m.pair_friction[None], (w, 1, 1))
    for pairs in (scene.hand_pairs, scene.table_pairs):
        if len(pairs):
            friction[:, pairs, 0] = params.friction[:, None]
            friction[:, pairs, 1] = params.friction[:, None]
    out["pair_friction"] = friction

    ob = scene.object_body
    body_mass = nominal("body_mass")
    body_inertia = nominal("body_inertia")
    ratio = params.object_mass / np.maximum(body_mass[:, ob], 1e-12)
    body_mass[:, ob] = params.object_mass
    body_inertia[:, ob] = body_inertia[:, ob] * ratio[:, None]
    out["body_mass"] = body_mass
    out["body_inertia"] = body_inertia

    gain = np.tile(m.actuator_gainprm[None], (w, 1, 1))
    bias = np.tile(m.actuator_biasprm[None], (w, 1, 1))
    act = scene.actuator_ids
    kp = scene.nominal_kp[act][None] * params.actuator_gain[:, None]
    gain[:, act, 0] = kp
    bias[:, act, 1] = -kp
    out["actuator_gainprm"] = gain
    out["actuator_biasprm"] = bias

    damping = np.tile(m.dof_damping[None], (w, 1))
    damping[:, scene.hand_dof_adr] *= params.joint_damping[:, None]
    out["dof_damping"] = damping

    if scene.table:
        table = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "table")
        geom_pos = nominal("geom_pos")
        geom_pos[:, table, 2] += params.table_height
        out["geom_pos"] = geom_pos
    return out


def check_schedule(scene, schedule: Schedule, state: State) -> None:
    """Shapes of every phase input against the model and the batch; ValueError if wrong.

    Args:
      scene: the assembled scene.
      schedule: the phases.
      state: the batch's initial state.

    Raises:
      ValueError: a phase input's shape does not match (the phase and field are named).
    """
    m, w = scene.model, state.n_worlds
    for p in schedule.phases:
        if isinstance(p, Loop):
            for kind, arrays in (("input", p.inputs), ("carry", p.carry)):
                for k, v in arrays.items():
                    if np.shape(v)[:1] != (w,):
                        raise ValueError(f"loop {p.name!r}: {kind} {k!r} has shape {np.shape(v)}, expected ({w}, ...)")
            continue
        if p.ctrl is not None and p.ctrl.shape != (w, m.nu):
            raise ValueError(f"phase {p.name!r}: ctrl has shape {p.ctrl.shape}, expected {(w, m.nu)}")
        if p.mocap_pos is not None and p.mocap_pos.shape != (w, m.nmocap, 3):
            raise ValueError(f"phase {p.name!r}: mocap_pos has shape {p.mocap_pos.shape}, expected {(w, m.nmocap, 3)}")
        if p.object_force is not None and p.object_force.shape != (w, 3):
            raise ValueError(f"phase {p.name!r}: object_force has shape {p.object_force.shape}, expected {(w, 3)}")
        if p.xfrc is not None and p.xfrc.shape != (w, m.nbody, 6):
            raise ValueError(f"phase {p.name!r}: xfrc has shape {p.xfrc.shape}, expected {(w, m.nbody, 6)}")


def phase_xfrc(scene, phase: Phase, n_worlds: int) -> np.ndarray:
    """The (W, nbody, 6) applied wrench a phase holds constant.

    Args:
      scene: the assembled scene.
      phase: the phase.
      n_worlds: W.

    Returns:
      (W, nbody, 6) ``xfrc_applied``.
    """
    xfrc = np.zeros((n_worlds, scene.model.nbody, 6)) if phase.xfrc is None else np.array(phase.xfrc, dtype=float)
    if phase.object_force is not None:
        xfrc[:, scene.object_body, :3] += phase.object_force
    return xfrc


def with_ctrl(state: State, ctrl: np.ndarray) -> State:
    """The same state with new controls.

    Args:
      state: a state.
      ctrl: (W, nu) controls.

    Returns:
      A new :class:`State`.
    """
    return replace(state, ctrl=np.asarray(ctrl, dtype=float).copy())
