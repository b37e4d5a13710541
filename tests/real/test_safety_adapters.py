"""Safety layer (joint margin, velocity, workspace) and the lazily imported hardware adapters."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from dexfactory.real.adapters import AllegroRos2Driver, DigitSensor, LeapDriver, RealSenseCamera, make_hand_driver
from dexfactory.real.interfaces import HardwareError, SafetyViolation
from dexfactory.real.profiles import CameraSpec, load_hardware
from dexfactory.real.safety import SafeHand, SafetyLimits, clamp_joint_targets, clamp_wrist, in_workspace


@pytest.fixture()
def limits(leap):
    return SafetyLimits.from_profile(load_hardware("leap"), leap.lower, leap.upper)


def test_targets_clamped_five_degrees_inside_the_stops(leap, limits):
    q = clamp_joint_targets(leap.upper + 1.0, None, 0.05, limits)
    np.testing.assert_allclose(q, leap.upper - np.deg2rad(5.0))
    q = clamp_joint_targets(leap.lower - 1.0, None, 0.05, limits)
    np.testing.assert_allclose(q, leap.lower + np.deg2rad(5.0))


def test_velocity_limit(leap, limits):
    q0 = 0.5 * (leap.lower + leap.upper)
    q = clamp_joint_targets(q0 + 1.0, q0, 0.05, limits)
    np.testing.assert_allclose(np.abs(q - q0), 3.0 * 0.05)         # profile: 3 rad/s at 20 Hz


def test_workspace_box_is_40cm(limits):
    np.testing.assert_allclose(limits.box_upper - limits.box_lower, [0.4, 0.4, 0.4])
    far = np.array([2.0, -2.0, 2.0])
    assert not in_workspace(far, limits)
    assert in_workspace(clamp_wrist(far, limits), limits)


def test_safe_hand_clamps_before_the_driver_and_estops(leap, limits):
    class Recording:
        joint_names, lower, upper = leap.joint_names, leap.lower, leap.upper
        sent = []

        def read_joint_states(self):
            return []

        def send_targets(self, q):
            self.sent.append(np.asarray(q))

        def estop(self):
            self.stopped = True

        def close(self):
            pass

    drv = Recording()
    safe = SafeHand(drv, limits, 0.05)
    safe.send_targets(leap.upper + 3.0)
    assert np.all(drv.sent[-1] <= limits.safe_upper + 1e-12)
    with pytest.raises(SafetyViolation):
        safe.send_targets(np.full(leap.dof, np.nan))
    safe.estop()
    with pytest.raises(SafetyViolation, match="e-stop"):
        safe.send_targets(np.zeros(leap.dof))


@pytest.mark.parametrize("module,build", [
    ("dynamixel_sdk", lambda hand: LeapDriver(load_hardware("leap"), hand.joint_names, hand.lower, hand.upper)),
    ("rclpy", lambda hand: AllegroRos2Driver(load_hardware("allegro_v4"), hand.joint_names, hand.lower, hand.upper)),
    ("digit_interface", lambda hand: DigitSensor("thumb", "D20001")),
    ("pyrealsense2", lambda hand: RealSenseCamera(CameraSpec(name="overview"))),
])
def test_adapters_name_the_missing_sdk(module, build, leap):
    if importlib.util.find_spec(module) is not None:
        pytest.skip(f"{module} is installed here")
    with pytest.raises(HardwareError) as err:
        build(leap)
    msg = str(err.value)
    assert module in msg and ("dexfactory[real]" in msg or "ROS 2" in msg)


def test_sim_profile_is_not_a_real_driver(leap):
    with pytest.raises(HardwareError, match="stand-in"):
        make_hand_driver(load_hardware("sim"), leap)
