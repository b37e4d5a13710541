"""Hardware interfaces the recorder talks to: a hand driver, cameras, tactile sensors.

Real adapters (:mod:`dexfactory.real.adapters`) and the MuJoCo stand-in
(:mod:`dexfactory.real.sim`) implement the same protocols, so everything above them
(safety, recorder, QA) is exercised here without hardware.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from dexfactory.errors import DexfactoryError


class HardwareError(DexfactoryError):
    """A device is missing, misconfigured or its SDK is not installed."""


class DriverTimeout(HardwareError):
    """A device stopped answering (no new sample within its timeout)."""


class SafetyViolation(HardwareError):
    """A command was refused by the safety layer (e-stop engaged)."""


@dataclass(frozen=True)
class JointState:
    """One joint-state sample: time (s, station clock), positions (rad), velocities, torques."""

    t: float
    position: np.ndarray
    velocity: np.ndarray
    torque: np.ndarray


@dataclass(frozen=True)
class ImageFrame:
    t: float
    rgb: np.ndarray            # (H, W, 3) uint8


@dataclass(frozen=True)
class TactileReading:
    t: float
    image: np.ndarray          # (h, w) uint8 contact/deformation image
    depth: np.ndarray | None   # (h, w) m when the sensor (or the sim) knows it, else None


@runtime_checkable
class HandDriver(Protocol):
    """A position-controlled multi-finger hand (joint vectors in hand.yaml order)."""

    joint_names: tuple[str, ...]
    lower: np.ndarray          # mechanical stops, rad
    upper: np.ndarray

    def read_joint_states(self) -> list[JointState]:
        """All joint-state samples since the last call (sampled at ~100 Hz); raises DriverTimeout."""

    def send_targets(self, q: np.ndarray) -> None:
        """Command joint position targets (already safety-clamped by :class:`SafeHand`)."""

    def estop(self) -> None:
        """Stop: hold the current position and refuse further targets."""

    def close(self) -> None: ...


@runtime_checkable
class Camera(Protocol):
    name: str
    width: int
    height: int
    fps: float

    def read(self) -> list[ImageFrame]:
        """Frames captured since the last call."""

    def close(self) -> None: ...


@runtime_checkable
class TactileSensor(Protocol):
    finger: str
    fps: float

    def read(self) -> list[TactileReading]:
        """Frames captured since the last call (a dropped frame is simply absent)."""

    def close(self) -> None: ...
