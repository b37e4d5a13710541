# LEAP Hand, right hand, 16 DoF. Kinematics and limits: see the header of right_hand.xml.
# Root frame: +x along the fingers, +z out of the palm, thumb/index on -y.
# Origin: the URDF palm_lower origin (near the index knuckle).
name: leap
mjcf: right_hand.xml
root_body: palm
safety_margin_deg: 5.0
palm_frame: {pos: [-0.045, 0.033, 0.0345], quat: [1.0, 0.0, 0.0, 0.0]}  # centre of the palm face
actuator: {kp: 5.0, kv: 0.0, forcerange: 3.0}   # DexGraspBench convention for 0.1 kg objects
joints:
  - {name: if_mcp, lower: -0.314, upper: 2.23}
  - {name: if_rot, lower: -1.047, upper: 1.047}
  - {name: if_pip, lower: -0.506, upper: 1.885}
  - {name: if_dip, lower: -0.366, upper: 2.042}
  - {name: mf_mcp, lower: -0.314, upper: 2.23}
  - {name: mf_rot, lower: -1.047, upper: 1.047}
  - {name: mf_pip, lower: -0.506, upper: 1.885}
  - {name: mf_dip, lower: -0.366, upper: 2.042}
  - {name: rf_mcp, lower: -0.314, upper: 2.23}
  - {name: rf_rot, lower: -1.047, upper: 1.047}
  - {name: rf_pip, lower: -0.506, upper: 1.885}
  - {name: rf_dip, lower: -0.366, upper: 2.042}
  - {name: th_cmc, lower: -0.349, upper: 2.094}
  - {name: th_axl, lower: -0.349, upper: 2.094}
  - {name: th_mcp, lower: -0.47, upper: 2.443}
  - {name: th_ipl, lower: -1.34, upper: 1.88}
fingers:
  index:
    joints: [if_mcp, if_rot, if_pip, if_dip]
    contact_bodies: [if_bs, if_px, if_md, if_ds]
    tip_site: index_tip
  middle:
    joints: [mf_mcp, mf_rot, mf_pip, mf_dip]
    contact_bodies: [mf_bs, mf_px, mf_md, mf_ds]
    tip_site: middle_tip
  ring:
    joints: [rf_mcp, rf_rot, rf_pip, rf_dip]
    contact_bodies: [rf_bs, rf_px, rf_md, rf_ds]
    tip_site: ring_tip
  thumb:
    joints: [th_cmc, th_axl, th_mcp, th_ipl]
    contact_bodies: [th_mp, th_bs, th_px, th_ds]
    tip_site: thumb_tip
palm_contact_bodies: [palm]
normalization:   # = the joint limits
  lower: [-0.314, -1.047, -0.506, -0.366, -0.314, -1.047, -0.506, -0.366, -0.314, -1.047, -0.506, -0.366, -0.349, -0.349, -0.47, -1.34]
  upper: [2.23, 1.047, 1.885, 2.042, 2.23, 1.047, 1.885, 2.042, 2.23, 1.047, 1.885, 2.042, 2.094, 2.094, 2.443, 1.88]
# Pads on the palmar side of the fingertip capsule (radius 0.011): pad +z = distal-link -x,
# pad x runs across the finger (link z), pad y along it (link y).
tactile_sensors:
  - {finger: thumb, body: th_ds, pos: [-0.011, -0.042, -0.015], quat: [0.7071068, 0.0, -0.7071068, 0.0], size: [0.020, 0.022], thickness: 0.003}
  - {finger: index, body: if_ds, pos: [-0.011, -0.032, 0.015], quat: [0.7071068, 0.0, -0.7071068, 0.0], size: [0.020, 0.022], thickness: 0.003}
  - {finger: middle, body: mf_ds, pos: [-0.011, -0.032, 0.015], quat: [0.7071068, 0.0, -0.7071068, 0.0], size: [0.020, 0.022], thickness: 0.003}
