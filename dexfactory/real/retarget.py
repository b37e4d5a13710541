"""DexPilot-style retargeting: human hand keypoints → robot joint targets, one optimisation per frame.

Cost (units: mm and degrees, so the weights compare like for like — 1° of a finger joint
moves its tip about 1 mm):

    10 · Σ_f ‖tip_f(q) − target_f‖²  +  1 · ‖q − q_prev‖²  +  100 · Σ_pairs relu(margin − ‖tip_i − tip_j‖)²

subject to the safe joint limits (a held joint's range is its held value; a coupled joint follows
its leader, ``hand.yaml`` couplings), warm-started from the previous frame's solution. The target
of each robot fingertip is the matching human fingertip mapped into the robot root frame by a
similarity transform fitted once per operator (:func:`calibrate`, the "hand-size calibration").
With calibration postures (a fist, thumb-to-finger pinches: :func:`Retargeter.calibrate`'s
``poses``) each finger's motion maps through its own linear map fitted so that every calibration
posture lands on the robot's own reachable pose for it (AnyTeleop / dex-retargeting calibrate the
same way): scaling motion by finger length alone asks a hand of other proportions (the Allegro)
for curls and pinch points it cannot reach.
The solution is smoothed with an EMA (α = 0.7 on the new solution) and the residual — the mean
mean fingertip error of the solved pose, mm — is reported every step as a quality signal.

The solver is a projected Gauss–Newton / Levenberg–Marquardt iteration written in JAX: the
problem is a 16-variable nonlinear least squares, which converges in a handful of
damped-normal-equation steps; first-order optax optimisers would need ~100 steps per frame to
reach the same residual and the 20 Hz budget would go to dispatch.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import jax
import jax.numpy as jnp
import numpy as np

from dexfactory.errors import ConfigError
from dexfactory.real.kinematics import JaxKinematics
from dexfactory.real.teleop import KEYPOINT_NAMES, TIP_INDEX

jax.config.update("jax_enable_x64", False)


@dataclass(frozen=True)
class RetargetConfig:
    tip_weight: float = 10.0             # per mm², relative to …
    joint_weight: float = 1.0            # … per deg² of change from the previous frame
    collision_weight: float = 100.0
    collision_margin_mm: float = 4.0     # fingertips kept ≥ this far apart (3–5 mm)
    ema_alpha: float = 0.7               # weight of the new solution
    iterations: int = 6
    damping: float = 1e-2

    def __post_init__(self):
        if not 3.0 <= self.collision_margin_mm <= 5.0:
            raise ConfigError(f"retarget: collision_margin_mm {self.collision_margin_mm} outside 3-5 mm")
        if not 0.0 < self.ema_alpha <= 1.0:
            raise ConfigError(f"retarget: ema_alpha {self.ema_alpha} must be in (0, 1]")


@dataclass(frozen=True)
class Calibration:
    """Similarity transform human wrist frame → robot root frame: p_robot = scale · R p_human + t.

    ``tip_offsets`` (per finger) make the operator's open hand land exactly on the robot's open
    pose, so what is retargeted is each fingertip's motion, not the two hands' shape difference.
    """

    scale: float
    rotation: np.ndarray
    translation: np.ndarray
    tip_offsets: np.ndarray | None = None
    open_points: np.ndarray | None = None       # human open-hand tips (k, 3)
    finger_scale: np.ndarray | None = None      # (k,) robot / human finger length
    finger_maps: np.ndarray | None = None       # (k, 3, 3) human tip motion -> robot tip motion (root frame)

    def apply(self, points: np.ndarray) -> np.ndarray:
        points = np.asarray(points)
        if self.open_points is None:
            return self.scale * points @ self.rotation.T + self.translation
        # per-finger: the open hand maps onto the robot's open pose, motion through the finger's map
        # (scaled by finger length until calibration postures fit one)
        maps = self.finger_maps
        if maps is None:
            maps = self.finger_scale[:, None, None] * self.rotation[None]
        moved = np.einsum("kij,kj->ki", maps, points - self.open_points)
        return self.scale * self.open_points @ self.rotation.T + self.translation + self.tip_offsets + moved


def umeyama(src: np.ndarray, dst: np.ndarray) -> Calibration:
    """Least-squares similarity transform src → dst (Umeyama 1991), rotation without reflection."""
    mu_s, mu_d = src.mean(0), dst.mean(0)
    xs, xd = src - mu_s, dst - mu_d
    cov = xd.T @ xs / len(src)
    u, sig, vt = np.linalg.svd(cov)
    sign = np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))])
    rot = u @ sign @ vt
    scale = float(np.trace(np.diag(sig) @ sign) / xs.var(0).sum())
    return Calibration(scale, rot, mu_d - scale * rot @ mu_s)


class Retargeter:
    """Per-frame DexPilot-style retargeting for one hand (see module docstring)."""

    def __init__(self, hand, config: RetargetConfig = RetargetConfig(), model=None):
        self.hand = hand
        self.config = config
        model = model if model is not None else hand.model()
        self.fingers = tuple(f for f in hand.fingers if f in TIP_INDEX)   # robot fingers with a human match
        if len(self.fingers) < 2:
            raise ConfigError(f"hand {hand.name}: needs >= 2 fingers named like the human ones {tuple(TIP_INDEX)}")
        cfgs = hand.config.fingers
        self.kin = JaxKinematics(model, hand.joint_names, hand.config.root_body)
        self._tips = self.kin.site_ids([cfgs[f].tip_site for f in self.fingers])
        first_joint_body = [model.jnt_bodyid[model.joint(cfgs[f].joints[0]).id] for f in self.fingers]
        self._bases = np.asarray(first_joint_body)
        self._human_tips = np.array([TIP_INDEX[f] for f in self.fingers])
        base_name = {f: ("thumb_metacarpal" if f == "thumb" else f"{f}_proximal") for f in self.fingers}
        self._human_bases = np.array([KEYPOINT_NAMES.index(base_name[f]) for f in self.fingers])
        # held joints (hand.yaml held_joints) get a zero-width range; coupled ones follow their leader
        lower, upper = hand.constrain(hand.safe_lower), hand.constrain(hand.safe_upper)
        held = [hand.joint_names.index(h.name) for h in hand.config.held_joints]
        lower[held] = upper[held] = hand.constrain(np.zeros(hand.dof))[held]
        self.lower = jnp.asarray(np.minimum(lower, upper), jnp.float32)
        self.upper = jnp.asarray(np.maximum(lower, upper), jnp.float32)
        index = {n: i for i, n in enumerate(hand.joint_names)}
        cp = hand.config.couplings
        self._couple = (np.array([index[c.joint] for c in cp], int), np.array([index[c.follows] for c in cp], int),
                        jnp.asarray([c.ratio for c in cp], jnp.float32), jnp.asarray([c.offset for c in cp], jnp.float32))
        self.q_open = hand.constrain(np.clip(np.zeros(hand.dof), hand.safe_lower, hand.safe_upper))
        pairs = [(i, j) for i in range(len(self.fingers)) for j in range(i + 1, len(self.fingers))]
        self._pairs = np.asarray(pairs)
        self.calibration: Calibration | None = None
        # pinch mode (DexPilot) only within a few cm: from 8 cm it pulled curled fingers towards the
        # thumb in wraps and the lateral pinch, out of the Allegro's reach
        self.pinch_near, self.pinch_far = 0.03, 0.05
        self._solve = jax.jit(self._build_solver())
        self.reset()

    # -------------------------------------------------------------- calibration
    def robot_points(self, q) -> tuple[np.ndarray, np.ndarray]:
        """(tips, finger bases) of the robot at ``q`` in the root frame, mm → m."""
        return np.asarray(self.kin.sites(jnp.asarray(q, jnp.float32), self._tips)), np.asarray(
            self.kin.bodies(jnp.asarray(q, jnp.float32), self._bases))

    def calibrate(self, open_keypoints: np.ndarray,
                  poses: dict[str, tuple[np.ndarray, tuple[str, ...]]] | None = None) -> Calibration:
        """Fit the human→robot mapping for one operator.

        Args:
          open_keypoints: (25, 3) the operator's open hand; fits the similarity transform (hand
            size, frame) and makes it land on the robot's open pose.
          poses: optional calibration postures by name: (keypoints (25, 3), fingers pinching the
            thumb in it), e.g. a fist and pinches (``ScriptedOperator.calibration_keypoints()``);
            each finger's motion map is then fitted so each posture lands on the robot's own pose
            for it (:meth:`robot_pose_for`).

        Returns:
          The :class:`Calibration`, also kept in ``self.calibration``.
        """
        tips, bases = self.robot_points(self.q_open)
        src = np.concatenate([open_keypoints[self._human_tips], open_keypoints[self._human_bases]])
        dst = np.concatenate([tips, bases])
        fit = umeyama(src, dst)
        human_tips = open_keypoints[self._human_tips]
        offsets = tips - fit.apply(human_tips)
        finger_scale = (np.linalg.norm(tips - bases, axis=1)
                        / np.linalg.norm(human_tips - open_keypoints[self._human_bases], axis=1))
        self.calibration = Calibration(fit.scale, fit.rotation, fit.translation, offsets, human_tips, finger_scale)
        if poses:
            self.calibration = replace(self.calibration, finger_maps=self._fit_finger_maps(poses))
        self.reset()
        return self.calibration

    def robot_pose_for(self, keypoints: np.ndarray, pinch: tuple[str, ...] = (), rounds: int = 24) -> np.ndarray:
        """The robot's own pose for a calibration posture (joint targets, (dof,)).

        The reachable pose nearest the current mapping's targets, then each pinch closed: thumb
        and finger targets moved to where both tips can meet, with the human's thumb–finger
        vector (hand-size scaled).

        Args:
          keypoints: (25, 3) human keypoints of the posture.
          pinch: robot finger names whose tips touch the thumb's in the posture.
          rounds: solver calls (each ``config.iterations`` Gauss–Newton steps, warm-started).

        Returns:
          Joint angles inside the safe limits.
        """
        cal = self.calibration
        human = np.asarray(keypoints)[self._human_tips]
        target = self.targets(keypoints)
        unknown = set(pinch) - set(self.fingers) | ({"thumb"} & set(pinch))
        if unknown or (pinch and "thumb" not in self.fingers):
            raise ConfigError(f"calibration pinch {pinch}: {self.hand.name} pinches its thumb with {self.fingers}")
        th = self.fingers.index("thumb") if "thumb" in self.fingers else None
        pinching = [self.fingers.index(f) for f in pinch]
        vec = {f: cal.scale * cal.rotation @ (human[f] - human[th]) for f in pinching}
        q = jnp.asarray(self.q_open, jnp.float32)
        for r in range(rounds):
            q, _ = self._solve(q, jnp.asarray(target * 1e3, jnp.float32))
            if pinching and r >= rounds // 3:
                tips, _ = self.robot_points(q)
                meet = np.mean([tips[th]] + [tips[f] - vec[f] for f in pinching], axis=0)
                target = target.copy()
                target[th] = meet
                for f in pinching:
                    target[f] = meet + vec[f]
        return np.asarray(q, float)

    def _fit_finger_maps(self, poses: dict[str, tuple[np.ndarray, tuple[str, ...]]]) -> np.ndarray:
        """Per finger, the 3×3 map of human tip motion (from the open hand) to robot tip motion that
        best sends each calibration posture onto the robot's pose for it; ridge towards the
        finger-length scaling for the directions no posture moves along."""
        cal = self.calibration
        tips_open, _ = self.robot_points(self.q_open)
        human = np.stack([np.asarray(kp)[self._human_tips] - cal.open_points for kp, _ in poses.values()])
        robot = np.stack([self.robot_points(self.robot_pose_for(kp, pinch))[0] - tips_open
                          for kp, pinch in poses.values()])
        ridge = 0.01 ** 2              # m²: a posture moving a tip 1 cm outweighs the prior
        maps = []
        for f in range(len(self.fingers)):
            prior = cal.finger_scale[f] * cal.rotation
            a = robot[:, f].T @ human[:, f] + ridge * prior
            b = human[:, f].T @ human[:, f] + ridge * np.eye(3)
            maps.append(a @ np.linalg.inv(b))
        return np.asarray(maps)

    def targets(self, keypoints: np.ndarray) -> np.ndarray:
        """Robot fingertip targets (root frame, m) for one frame of human keypoints (25, 3).

        Each tip follows its own human tip (offset-calibrated, motion scaled by finger length);
        where the human thumb approaches a finger (DexPilot's pinch case: closer than
        ``pinch_far`` m, fully below ``pinch_near``), the pair's targets are pulled together so the
        robot thumb–finger vector equals the scaled human one, whatever the hands' shape difference.
        """
        if self.calibration is None:
            raise ConfigError("retargeter not calibrated; call calibrate(open_hand_keypoints) first")
        cal = self.calibration
        human = np.asarray(keypoints)[self._human_tips]
        target = cal.apply(human)
        if "thumb" not in self.fingers:
            return target
        th = self.fingers.index("thumb")
        shift = np.zeros_like(target)
        thumb_shifts = []
        for f in range(len(self.fingers)):
            if f == th:
                continue
            v_h = human[f] - human[th]
            a = np.clip((self.pinch_far - np.linalg.norm(v_h)) / (self.pinch_far - self.pinch_near), 0.0, 1.0)
            if a == 0.0:
                continue
            gap = (target[f] - target[th]) - cal.scale * cal.rotation @ v_h
            shift[f] -= 0.5 * a * gap
            thumb_shifts.append(0.5 * a * gap)
        if thumb_shifts:
            shift[th] = np.mean(thumb_shifts, axis=0)
        return target + shift

    # -------------------------------------------------------------- solver
    def _build_solver(self):
        cfg, kin, tips, pairs = self.config, self.kin, self._tips, self._pairs
        w_tip, w_joint, w_col = np.sqrt(cfg.tip_weight), np.sqrt(cfg.joint_weight), np.sqrt(cfg.collision_weight)
        lower, upper = self.lower, self.upper
        deg = 180.0 / np.pi
        follow, lead, ratio, offset = self._couple

        def couple(q):
            return q.at[follow].set(ratio * q[lead] + offset) if len(follow) else q

        def residuals(q, target_mm, q_prev):
            p = kin.sites(couple(q), tips) * 1e3
            r_tip = w_tip * (p - target_mm).ravel()
            r_joint = w_joint * (q - q_prev) * deg
            d = jnp.linalg.norm(p[pairs[:, 0]] - p[pairs[:, 1]] + 1e-9, axis=-1)
            r_col = w_col * jax.nn.relu(cfg.collision_margin_mm - d)
            return jnp.concatenate([r_tip, r_joint, r_col])

        jac = jax.jacfwd(residuals)

        def solve(q_prev, target_mm):
            def step(_, q):
                r = residuals(q, target_mm, q_prev)
                J = jac(q, target_mm, q_prev)
                JtJ, g = J.T @ J, J.T @ r
                # active set: a joint on its limit that the gradient pushes outwards is held there and
                # the step solved for the others; clipping a full step instead stalls at the limit
                # (the coupled step assumed that joint moved), far from the constrained optimum
                held = ((q <= lower + 1e-6) & (g > 0)) | ((q >= upper - 1e-6) & (g < 0))
                free = jnp.where(held, 0.0, 1.0)
                A = JtJ * free[:, None] * free[None, :] + jnp.diag(1.0 - free)
                A = A + cfg.damping * (jnp.diag(jnp.diag(JtJ)) + jnp.eye(q.shape[0]))
                dq = jnp.linalg.solve(A, -g * free)
                return jnp.clip(q + dq, lower, upper)

            q = couple(jax.lax.fori_loop(0, cfg.iterations, step, jnp.clip(q_prev, lower, upper)))
            p = kin.sites(q, tips) * 1e3
            residual = jnp.mean(jnp.linalg.norm(p - target_mm, axis=-1))
            return q, residual

        return solve

    def reset(self, q0: np.ndarray | None = None) -> None:
        """Start a new episode from ``q0`` (default: the open pose)."""
        q0 = self.q_open if q0 is None else np.asarray(q0)
        self._q_solved = jnp.asarray(q0, jnp.float32)
        self._q_smooth = np.asarray(q0, float)

    def step(self, keypoints: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
        """One frame: returns (smoothed joint targets (dof,), residual mm, raw solution)."""
        target_mm = jnp.asarray(self.targets(keypoints) * 1e3, jnp.float32)
        q, residual = self._solve(self._q_solved, target_mm)
        self._q_solved = q
        q_raw = np.asarray(q, float)
        a = self.config.ema_alpha
        self._q_smooth = a * q_raw + (1 - a) * self._q_smooth
        return self._q_smooth.copy(), float(residual), q_raw
