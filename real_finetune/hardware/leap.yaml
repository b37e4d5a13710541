# LEAP Hand: 16 Dynamixel XC330 servos on one U2D2 bus.
name: leap
hand: leap
driver: leap_dynamixel
native_control_hz: 100
joint_state_hz: 100
control_hz: 20
safety_margin_deg: 5.0
max_joint_velocity: 3.0
workspace:
  center: [0.5, 0.0, 0.25]
  size: [0.4, 0.4, 0.4]
cameras:
  - {name: overview, serial: "", width: 640, height: 480, fps: 30}
  - {name: wrist, serial: "", width: 640, height: 480, fps: 30}
tactile:
  fingers: [thumb, index, middle]
  fps: 30
  serials: {}
sync_slop_s: 0.015
dynamixel:
  port: /dev/ttyUSB0
  baudrate: 4000000
  ids: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]
  protocol: 2.0
  kp: 600
  kd: 200
  current_limit: 350
