# Allegro Hand V4, right hand, 16 DoF. Kinematics and limits: see the header of right_hand.xml.
# Root frame: +x along the fingers, +z out of the palm, thumb/index on -y. Origin: middle knuckle.
name: allegro
mjcf: right_hand.xml
root_body: palm
safety_margin_deg: 5.0
palm_frame: {pos: [-0.0475, 0.0, 0.0111], quat: [1.0, 0.0, 0.0, 0.0]}  # centre of the palm face
actuator: {kp: 5.0, kv: 0.0, forcerange: 3.0}   # DexGraspBench convention for 0.1 kg objects
joints:
  - {name: ffj0, lower: -0.47, upper: 0.47}
  - {name: ffj1, lower: -0.196, upper: 1.61}
  - {name: ffj2, lower: -0.174, upper: 1.709}
  - {name: ffj3, lower: -0.227, upper: 1.618}
  - {name: mfj0, lower: -0.47, upper: 0.47}
  - {name: mfj1, lower: -0.196, upper: 1.61}
  - {name: mfj2, lower: -0.174, upper: 1.709}
  - {name: mfj3, lower: -0.227, upper: 1.618}
  - {name: rfj0, lower: -0.47, upper: 0.47}
  - {name: rfj1, lower: -0.196, upper: 1.61}
  - {name: rfj2, lower: -0.174, upper: 1.709}
  - {name: rfj3, lower: -0.227, upper: 1.618}
  - {name: thj0, lower: 0.263, upper: 1.396}
  - {name: thj1, lower: -0.105, upper: 1.163}
  - {name: thj2, lower: -0.189, upper: 1.644}
  - {name: thj3, lower: -0.162, upper: 1.719}
fingers:
  index:
    joints: [ffj0, ffj1, ffj2, ffj3]
    contact_bodies: [ff_base, ff_proximal, ff_medial, ff_distal]
    tip_site: index_tip
  middle:
    joints: [mfj0, mfj1, mfj2, mfj3]
    contact_bodies: [mf_base, mf_proximal, mf_medial, mf_distal]
    tip_site: middle_tip
  ring:
    joints: [rfj0, rfj1, rfj2, rfj3]
    contact_bodies: [rf_base, rf_proximal, rf_medial, rf_distal]
    tip_site: ring_tip
  thumb:
    joints: [thj0, thj1, thj2, thj3]
    contact_bodies: [th_base, th_proximal, th_medial, th_distal]
    tip_site: thumb_tip
palm_contact_bodies: [palm]
normalization:   # = the joint limits
  lower: [-0.47, -0.196, -0.174, -0.227, -0.47, -0.196, -0.174, -0.227, -0.47, -0.196, -0.174, -0.227, 0.263, -0.105, -0.189, -0.162]
  upper: [0.47, 1.61, 1.709, 1.618, 0.47, 1.61, 1.709, 1.618, 0.47, 1.61, 1.709, 1.618, 1.396, 1.163, 1.644, 1.719]
# Pads on the palmar side of the fingertip capsule (radius 0.012): pad +z = distal-link +x,
# pad x runs along the finger, pad y across it.
tactile_sensors:
  - {finger: thumb, body: th_distal, pos: [0.012, 0.0, 0.039], quat: [0.7071068, 0.0, 0.7071068, 0.0], size: [0.020, 0.020], thickness: 0.003}
  - {finger: index, body: ff_distal, pos: [0.012, 0.0, 0.024], quat: [0.7071068, 0.0, 0.7071068, 0.0], size: [0.020, 0.020], thickness: 0.003}
  - {finger: middle, body: mf_distal, pos: [0.012, 0.0, 0.024], quat: [0.7071068, 0.0, 0.7071068, 0.0], size: [0.020, 0.020], thickness: 0.003}
