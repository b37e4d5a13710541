"""Thin adapters for real hardware. Each SDK is imported only when its adapter is built.

- :class:`LeapDriver` — LEAP hand, 16 Dynamixel servos via ``dynamixel_sdk``
- :class:`AllegroRos2Driver` — Allegro V4 through the allegro_hand_ros2 topics via ``rclpy``
- :class:`DigitSensor` — DIGIT tactile sensor via ``digit_interface``
- :class:`RealSenseCamera` — Intel RealSense D435i colour stream via ``pyrealsense2``

None of this can run on a machine without the devices; what is tested here is that each
adapter fails with a :class:`HardwareError` naming the missing package and the install line.
"""

from __future__ import annotations

import importlib
import time

import numpy as np

from dexfactory.real.interfaces import DriverTimeout, HardwareError, ImageFrame, JointState, TactileReading
from dexfactory.real.profiles import CameraSpec, HardwareProfile, Ros2Spec

_INSTALL = {
    "dynamixel_sdk": "pip install 'dexfactory[real]'  (or: pip install dynamixel-sdk)",
    "digit_interface": "pip install 'dexfactory[real]'  (or: pip install digit-interface)",
    "pyrealsense2": "pip install 'dexfactory[real]'  (or: pip install pyrealsense2)",
    "rclpy": "install ROS 2 Humble and the allegro_hand_ros2 driver, then `source /opt/ros/humble/setup.bash` "
             "(rclpy is not on PyPI)",
    "sensor_msgs": "install ROS 2 Humble (sensor_msgs ships with it) and source its setup.bash",
}


def require_sdk(module: str, device: str):
    """Import an SDK module or raise :class:`HardwareError` saying how to install it."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise HardwareError(
            f"{device} needs the Python package '{module}', which is not installed: {_INSTALL[module]}"
        ) from exc


class LeapDriver:
    """LEAP hand on a U2D2 bus; positions in LEAP sim convention (servo zero = π)."""

    ADDR_TORQUE_ENABLE, ADDR_GOAL_POSITION, ADDR_PRESENT_CURRENT = 64, 116, 126
    TICKS_PER_RAD = 4096 / (2 * np.pi)

    def __init__(self, profile: HardwareProfile, joint_names, lower, upper, timeout_s: float = 0.1):
        sdk = require_sdk("dynamixel_sdk", "the LEAP hand driver")
        if profile.dynamixel is None:
            raise HardwareError(f"hardware profile {profile.name!r}: add a `dynamixel:` section (port, ids)")
        self.joint_names, self.lower, self.upper = tuple(joint_names), np.asarray(lower), np.asarray(upper)
        cfg = profile.dynamixel
        self._sdk, self._ids, self._timeout = sdk, list(cfg.ids), timeout_s
        self._port = sdk.PortHandler(cfg.port)
        self._packet = sdk.PacketHandler(cfg.protocol)
        if not self._port.openPort() or not self._port.setBaudRate(cfg.baudrate):
            raise HardwareError(f"LEAP hand: cannot open {cfg.port} at {cfg.baudrate} baud; check the U2D2 cable "
                                f"and `dynamixel.port` in the hardware profile")
        # one sync read of current (2 B) + velocity (4 B) + position (4 B), one sync write of goals
        self._reader = sdk.GroupSyncRead(self._port, self._packet, self.ADDR_PRESENT_CURRENT, 10)
        self._writer = sdk.GroupSyncWrite(self._port, self._packet, self.ADDR_GOAL_POSITION, 4)
        for i in self._ids:
            self._reader.addParam(i)
            self._packet.write1ByteTxRx(self._port, i, self.ADDR_TORQUE_ENABLE, 1)
        self._stopped = False

    def read_joint_states(self) -> list[JointState]:
        t0 = time.monotonic()
        while self._reader.txRxPacket() != self._sdk.COMM_SUCCESS:
            if time.monotonic() - t0 > self._timeout:
                raise DriverTimeout(f"LEAP hand: no answer from servos {self._ids} within {self._timeout} s")
        raw = np.array([[self._reader.getData(i, self.ADDR_PRESENT_CURRENT, 2),
                         self._reader.getData(i, self.ADDR_PRESENT_CURRENT + 2, 4),
                         self._reader.getData(i, self.ADDR_PRESENT_CURRENT + 6, 4)] for i in self._ids], np.int64)
        signed = np.where(raw >= 2**31, raw - 2**32, raw)
        current = np.where(raw[:, 0] >= 2**15, raw[:, 0] - 2**16, raw[:, 0]) * 1e-3     # A (approx. torque proxy)
        vel = signed[:, 1] * 0.229 * 2 * np.pi / 60                                      # rev/min units -> rad/s
        pos = signed[:, 2] / self.TICKS_PER_RAD - np.pi
        return [JointState(time.monotonic(), pos, vel, current)]

    def send_targets(self, q: np.ndarray) -> None:
        if self._stopped:
            return
        ticks = np.round((np.asarray(q) + np.pi) * self.TICKS_PER_RAD).astype(np.int64)
        self._writer.clearParam()
        for i, v in zip(self._ids, ticks):
            self._writer.addParam(i, int(v).to_bytes(4, "little", signed=False))
        self._writer.txPacket()

    def estop(self) -> None:
        self._stopped = True
        for i in self._ids:
            self._packet.write1ByteTxRx(self._port, i, self.ADDR_TORQUE_ENABLE, 0)

    def close(self) -> None:
        self._port.closePort()


class AllegroRos2Driver:
    """Allegro V4 through allegro_hand_ros2: JointState in on ``state_topic``, targets out on ``command_topic``."""

    def __init__(self, profile: HardwareProfile, joint_names, lower, upper, timeout_s: float = 0.1):
        rclpy = require_sdk("rclpy", "the Allegro V4 ROS 2 driver")
        try:
            from sensor_msgs.msg import JointState as RosJointState  # noqa: PLC0415 - ROS only exists when sourced
            from std_msgs.msg import String
        except ImportError as exc:
            raise HardwareError(f"the Allegro V4 ROS 2 driver needs sensor_msgs/std_msgs: {_INSTALL['sensor_msgs']}") from exc
        ros = profile.ros2 or Ros2Spec()
        self.joint_names, self.lower, self.upper = tuple(joint_names), np.asarray(lower), np.asarray(upper)
        self._rclpy, self._Msg, self._String, self._timeout = rclpy, RosJointState, String, timeout_s
        if not rclpy.ok():
            rclpy.init()
        self._node = rclpy.create_node("dexfactory_recorder")
        self._pending: list[JointState] = []
        self._node.create_subscription(RosJointState, ros.state_topic, self._on_state, 10)
        self._cmd = self._node.create_publisher(RosJointState, ros.command_topic, 10)
        self._lib = self._node.create_publisher(String, ros.estop_topic, 10)
        self._last_msg = time.monotonic()

    def _on_state(self, msg) -> None:
        t = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        n = len(self.joint_names)
        self._pending.append(JointState(t, np.asarray(msg.position[:n]), np.asarray(msg.velocity[:n] or np.zeros(n)),
                                        np.asarray(msg.effort[:n] or np.zeros(n))))
        self._last_msg = time.monotonic()

    def read_joint_states(self) -> list[JointState]:
        self._rclpy.spin_once(self._node, timeout_sec=0.0)
        if time.monotonic() - self._last_msg > self._timeout:
            raise DriverTimeout(f"Allegro V4: no joint state within {self._timeout} s; is allegro_hand_ros2 running?")
        out, self._pending = self._pending, []
        return out

    def send_targets(self, q: np.ndarray) -> None:
        msg = self._Msg()
        msg.name = list(self.joint_names)
        msg.position = [float(v) for v in q]
        self._cmd.publish(msg)

    def estop(self) -> None:
        msg = self._String()
        msg.data = "off"
        self._lib.publish(msg)

    def close(self) -> None:
        self._node.destroy_node()


class DigitSensor:
    """One DIGIT sensor; the tactile image is the per-pixel difference from the no-contact reference."""

    def __init__(self, finger: str, serial: str, fps: float = 30.0):
        digit_interface = require_sdk("digit_interface", f"the DIGIT sensor on the {finger} finger")
        if not serial:
            raise HardwareError(f"DIGIT on {finger}: set `tactile.serials.{finger}` in the hardware profile")
        self.finger, self.fps = finger, fps
        self._digit = digit_interface.Digit(serial)
        self._digit.connect()
        self._reference = self._grab().astype(np.int16)   # the no-contact reference, captured at session start

    def _grab(self) -> np.ndarray:
        frame = self._digit.get_frame()
        if frame is None:
            raise DriverTimeout(f"DIGIT on {self.finger}: no frame")
        return np.asarray(frame)

    def read(self) -> list[TactileReading]:
        frame = self._grab().astype(np.int16)
        diff = np.abs(frame - self._reference).mean(axis=-1)
        return [TactileReading(time.monotonic(), np.clip(diff * 4, 0, 255).astype(np.uint8), None)]

    def close(self) -> None:
        self._digit.disconnect()


class RealSenseCamera:
    """RealSense colour stream (RGB8) at the profile's resolution and rate."""

    def __init__(self, spec: CameraSpec):
        rs = require_sdk("pyrealsense2", f"the RealSense camera {spec.name!r}")
        self.name, self.width, self.height, self.fps = spec.name, spec.width, spec.height, spec.fps
        self._pipe = rs.pipeline()
        cfg = rs.config()
        if spec.serial:
            cfg.enable_device(spec.serial)
        cfg.enable_stream(rs.stream.color, spec.width, spec.height, rs.format.rgb8, int(spec.fps))
        self._pipe.start(cfg)

    def read(self) -> list[ImageFrame]:
        frames = self._pipe.poll_for_frames()
        if not frames:
            return []
        color = frames.get_color_frame()
        return [ImageFrame(color.get_timestamp() * 1e-3, np.asanyarray(color.get_data()).copy())]

    def close(self) -> None:
        self._pipe.stop()


def make_hand_driver(profile: HardwareProfile, hand):
    """The real driver named by ``profile.driver`` (use :mod:`dexfactory.real.sim` for ``sim``)."""
    if profile.driver == "leap_dynamixel":
        return LeapDriver(profile, hand.joint_names, hand.lower, hand.upper)
    if profile.driver == "allegro_ros2":
        return AllegroRos2Driver(profile, hand.joint_names, hand.lower, hand.upper)
    raise HardwareError(f"hardware profile {profile.name!r}: driver {profile.driver!r} is the simulated "
                        f"stand-in; build it with dexfactory.real.sim.SimRig")
