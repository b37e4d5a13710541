"""Declarative configs of the real side (``real_finetune/``): hardware, reality, QA, sessions.

Each is a pydantic model loaded from YAML by name (``load_hardware("allegro_v4")``) or by path.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

from dexfactory.resources import resolve
from dexfactory.yamlconfig import load_model


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Workspace(_Strict):
    """Axis-aligned Cartesian box the wrist must stay in (default 40×40×40 cm)."""

    center: tuple[float, float, float] = (0.0, 0.0, 0.2)
    size: tuple[float, float, float] = (0.4, 0.4, 0.4)

    @field_validator("size")
    @classmethod
    def _positive(cls, v):
        if min(v) <= 0:
            raise ValueError("every workspace size must be > 0 m")
        return v


class CameraSpec(_Strict):
    name: str
    serial: str = ""
    width: int = Field(640, gt=0)
    height: int = Field(480, gt=0)
    fps: float = Field(30.0, gt=0)


class TactileSpec(_Strict):
    fingers: tuple[str, ...] = ("thumb", "index", "middle")
    fps: float = Field(30.0, gt=0)
    serials: dict[str, str] = {}


class Ros2Spec(_Strict):
    state_topic: str = "/allegroHand_0/joint_states"
    command_topic: str = "/allegroHand_0/joint_cmd"
    estop_topic: str = "/allegroHand_0/lib_cmd"


class DynamixelSpec(_Strict):
    port: str = "/dev/ttyUSB0"
    baudrate: int = 4_000_000
    ids: tuple[int, ...] = tuple(range(16))
    protocol: float = 2.0
    kp: int = 600
    kd: int = 200
    current_limit: int = 350


class HardwareProfile(_Strict):
    """One robot station: which hand and driver, rates, safety limits, sensors."""

    name: str
    hand: str
    driver: Literal["sim", "allegro_ros2", "leap_dynamixel"]
    native_control_hz: float = Field(gt=0)
    joint_state_hz: float = Field(100.0, gt=0)
    control_hz: float = Field(20.0, gt=0)
    safety_margin_deg: float = Field(5.0, ge=0, le=30)
    max_joint_velocity: float = Field(3.0, gt=0)
    workspace: Workspace = Workspace()
    cameras: tuple[CameraSpec, ...] = ()
    tactile: TactileSpec = TactileSpec()
    sync_slop_s: float = Field(0.015, ge=0)
    ros2: Ros2Spec | None = None
    dynamixel: DynamixelSpec | None = None


class RealityProfile(_Strict):
    """How the sim stand-in's physics and sensors differ from nominal (the sim-to-real gap)."""

    name: str
    friction_scale: float = Field(1.0, gt=0)
    actuator_gain_scale: float = Field(1.0, gt=0)
    joint_damping_scale: float = Field(1.0, gt=0)
    object_mass_scale: float = Field(1.0, gt=0)
    command_latency_s: float = Field(0.0, ge=0, le=0.5)
    # fraction of the hand's own weight that the arm and the servos' gravity feed-forward carry
    # (1 = the validation protocol's weightless hand)
    hand_weight_carried: float = Field(1.0, ge=0, le=1)
    joint_noise_std: float = Field(0.0, ge=0)
    torque_noise_std: float = Field(0.0, ge=0)
    camera_noise_std: float = Field(0.0, ge=0)
    tactile_blur_sigma_px: float = Field(0.0, ge=0)
    tactile_noise_std: float = Field(0.0, ge=0)
    tactile_dropout_prob: float = Field(0.0, ge=0, le=1)
    seed: int = 0


class QAThresholds(_Strict):
    """Episode filters (first seed) and the thresholds of the derived metrics."""

    name: str = "default"
    max_residual_mm: float = Field(5.0, gt=0)
    min_finger_contacts: int = Field(3, ge=1)
    min_palm_grasp_contacts: int = Field(2, ge=1)      # palm-opposition types, palm counted where recorded
    max_joint_velocity: float = Field(5.0, gt=0)
    velocity_window_s: float = Field(0.03, ge=0)        # joint velocity = position change over this window
    max_tactile_dropout: float = Field(0.02, ge=0, le=1)
    min_stable_grasp_s: float = Field(2.0, ge=0)
    contact_gap_s: float = Field(0.1, ge=0)            # contact drop-outs this short do not break the hold
    max_mean_jerk: float = Field(400.0, gt=0)
    contact_depth_m: float = Field(0.0005, gt=0)
    lift_height_m: float = Field(0.05, gt=0)
    stable_phases: tuple[str, ...] = ("hold", "lift")


class SplitTargets(_Strict):
    train: int = Field(50, ge=0)
    val: int = Field(10, ge=0)
    test: int = Field(10, ge=0)

    @property
    def total(self) -> int:
        return self.train + self.val + self.test


class SessionTemplate(_Strict):
    """Targets from which a session plan is generated (see :mod:`dexfactory.real.sessions`)."""

    name: str
    hand: str = "allegro"
    grasp_types: tuple[str | int, ...]
    objects: tuple[str, ...] = ()
    object_set: str = "household"
    n_objects: int = Field(5, ge=1)
    demos_per_hour: float = Field(25.0, gt=0)
    warmup_minutes: float = Field(5.0, ge=0)
    block_minutes: float = Field(60.0, gt=0)
    break_minutes: float = Field(10.0, ge=0)
    blocks: int = Field(2, ge=1)
    rotation_hours: float = Field(2.0, gt=0)
    operators: tuple[str, ...] = ("op_a",)
    split_targets: SplitTargets = SplitTargets()


class QualificationTest(_Strict):
    name: str = "qualification"
    grasp_type: str | int = "medium_wrap"
    n_objects: int = Field(10, ge=1)
    object_set: str = "household"
    pass_rate: float = Field(0.85, gt=0, le=1)


def _load(kind: str, name_or_path: str | Path, model):
    return load_model(resolve("real_finetune", name_or_path, subdir=kind), model)


def load_hardware(name_or_path: str | Path = "sim") -> HardwareProfile:
    return _load("hardware", name_or_path, HardwareProfile)


def load_reality(name_or_path: str | Path = "default") -> RealityProfile:
    return _load("reality", name_or_path, RealityProfile)


def station_hardware(hand_name: str) -> str:
    """The shipped hardware profile of the sim stand-in (driver ``sim``) for a hand.

    Args:
      hand_name: the hand the station drives.

    Returns:
      The profile's name (``real_finetune/hardware/<name>.yaml``).

    Raises:
      ConfigError: no shipped stand-in profile drives that hand.
    """
    from dexfactory.errors import ConfigError  # noqa: PLC0415
    from dexfactory.resources import tree  # noqa: PLC0415

    names = sorted(p.stem for p in (tree("real_finetune") / "hardware").glob("*.yaml"))
    for name in names:
        prof = load_hardware(name)
        if prof.driver == "sim" and prof.hand == hand_name:
            return name
    raise ConfigError(f"real_finetune/hardware/: no sim stand-in profile for hand {hand_name!r} (profiles: "
                      f"{', '.join(names)}); add one with driver: sim and hand: {hand_name}")


def load_qa(name_or_path: str | Path = "default") -> QAThresholds:
    return _load("qa", name_or_path, QAThresholds)


def load_session_template(name_or_path: str | Path = "precision_gap") -> SessionTemplate:
    return _load("sessions", name_or_path, SessionTemplate)


def load_qualification(name_or_path: str | Path = "qualification") -> QualificationTest:
    return _load("sessions", name_or_path, QualificationTest)
