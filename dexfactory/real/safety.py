"""Safety layer between the retargeter and any hand driver.

Joint targets are clamped 5° (the profile's margin) inside the mechanical stops, limited in
velocity, and the wrist must stay in the Cartesian workspace box — all before a command
reaches the driver. Pure functions over arrays plus a thin :class:`SafeHand` wrapper.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dexfactory.real.interfaces import HandDriver, JointState, SafetyViolation
from dexfactory.real.profiles import HardwareProfile


@dataclass(frozen=True)
class SafetyLimits:
    safe_lower: np.ndarray          # rad, margin inside the stops
    safe_upper: np.ndarray
    max_velocity: float             # rad/s on commanded targets
    box_lower: np.ndarray           # (3,) m
    box_upper: np.ndarray

    @classmethod
    def from_profile(cls, profile: HardwareProfile, lower: np.ndarray, upper: np.ndarray) -> "SafetyLimits":
        lower, upper = np.asarray(lower, float), np.asarray(upper, float)
        margin = np.deg2rad(profile.safety_margin_deg)
        # a joint narrower than two margins keeps its centre instead of inverting the range
        mid = 0.5 * (lower + upper)
        safe_lo = np.minimum(lower + margin, mid)
        safe_hi = np.maximum(upper - margin, mid)
        c, s = np.asarray(profile.workspace.center), np.asarray(profile.workspace.size)
        return cls(safe_lo, safe_hi, profile.max_joint_velocity, c - s / 2, c + s / 2)


def clamp_joint_targets(q: np.ndarray, q_prev: np.ndarray | None, dt: float, limits: SafetyLimits) -> np.ndarray:
    """Targets inside the safe range and no faster than ``max_velocity`` from the previous target."""
    q = np.asarray(q, float)
    if not np.all(np.isfinite(q)):
        raise SafetyViolation("joint targets contain NaN/inf; refusing to command the hand")
    if q_prev is not None:
        step = limits.max_velocity * dt
        q = np.clip(q, q_prev - step, q_prev + step)
    return np.clip(q, limits.safe_lower, limits.safe_upper)


def clamp_wrist(pos: np.ndarray, limits: SafetyLimits) -> np.ndarray:
    """Project a wrist position into the workspace box (the arm's soft limit)."""
    return np.clip(np.asarray(pos, float), limits.box_lower, limits.box_upper)


def in_workspace(pos: np.ndarray, limits: SafetyLimits) -> bool:
    p = np.asarray(pos, float)
    return bool(np.all(p >= limits.box_lower) and np.all(p <= limits.box_upper))


class SafeHand:
    """Wraps a :class:`HandDriver`; every target passes :func:`clamp_joint_targets` first."""

    def __init__(self, driver: HandDriver, limits: SafetyLimits, control_dt: float):
        self.driver = driver
        self.limits = limits
        self.control_dt = control_dt
        self._last: np.ndarray | None = None
        self._stopped = False
        self.n_clamped = 0              # commands that had to be changed

    @property
    def joint_names(self):
        return self.driver.joint_names

    def read_joint_states(self) -> list[JointState]:
        states = self.driver.read_joint_states()
        if self._last is None and states:
            self._last = np.clip(states[-1].position, self.limits.safe_lower, self.limits.safe_upper)
        return states

    def send_targets(self, q: np.ndarray) -> np.ndarray:
        """Clamp and send; returns the target actually commanded."""
        if self._stopped:
            raise SafetyViolation("e-stop engaged; call reset() before sending targets")
        safe = clamp_joint_targets(q, self._last, self.control_dt, self.limits)
        if not np.allclose(safe, q):
            self.n_clamped += 1
        self.driver.send_targets(safe)
        self._last = safe
        return safe

    def start_episode(self) -> None:
        """Forget the previous target: the velocity limit restarts from the next joint reading."""
        self._last = None

    def estop(self) -> None:
        self._stopped = True
        self.driver.estop()

    def reset(self) -> None:
        self._stopped = False

    def close(self) -> None:
        self.driver.close()
