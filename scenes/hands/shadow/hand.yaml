# Shadow Dexterous Hand (E-series), right hand, 24 joints: 2 wrist + 22 hand, of which the four
# distal joints (J1) follow their middle joints (J2). Kinematics: see the header of right_hand.xml.
# Root frame: +x along the fingers, +z out of the palm, thumb/index on -y. Origin: the palm link's
# origin at the wrist end of the palm.
name: shadow
mjcf: right_hand.xml
root_body: forearm
safety_margin_deg: 5.0
palm_frame: {pos: [0.047, -0.01, 0.011], quat: [1.0, 0.0, 0.0, 0.0]}  # centre of the palm face
actuator:
  kp: 5.0          # DexGraspBench convention for 0.1 kg objects, as Allegro/LEAP
  kv: 0.0
  forcerange: 3.0
  # Stage 2's squeeze (the strongest QP contact force; the job default is 2 N): at 2 N no
  # Shadow power wrap holds the six pushes (two or three links still press after the squeeze);
  # at 8 N the wraps hold and the tripod still validates (docs/architecture.md, Shadow status).
  squeeze_force: 8.0
  per_joint:       # the wrist servos are stiffer (the hardware's wrist motors are the strongest)
    WRJ2: {kp: 20.0, forcerange: 10.0}
    WRJ1: {kp: 20.0, forcerange: 10.0}
joints:
  - {name: WRJ2, lower: -0.5236, upper: 0.1745}
  - {name: WRJ1, lower: -0.6981, upper: 0.4887}
  - {name: FFJ4, lower: -0.3491, upper: 0.3491}
  - {name: FFJ3, lower: -0.2618, upper: 1.5708}
  - {name: FFJ2, lower: 0.0, upper: 1.5708}
  - {name: FFJ1, lower: 0.0, upper: 1.5708}
  - {name: MFJ4, lower: -0.3491, upper: 0.3491}
  - {name: MFJ3, lower: -0.2618, upper: 1.5708}
  - {name: MFJ2, lower: 0.0, upper: 1.5708}
  - {name: MFJ1, lower: 0.0, upper: 1.5708}
  - {name: RFJ4, lower: -0.3491, upper: 0.3491}
  - {name: RFJ3, lower: -0.2618, upper: 1.5708}
  - {name: RFJ2, lower: 0.0, upper: 1.5708}
  - {name: RFJ1, lower: 0.0, upper: 1.5708}
  - {name: LFJ5, lower: 0.0, upper: 0.7854}
  - {name: LFJ4, lower: -0.3491, upper: 0.3491}
  - {name: LFJ3, lower: -0.2618, upper: 1.5708}
  - {name: LFJ2, lower: 0.0, upper: 1.5708}
  - {name: LFJ1, lower: 0.0, upper: 1.5708}
  - {name: THJ5, lower: -1.0472, upper: 1.0472}
  - {name: THJ4, lower: 0.0, upper: 1.2217}
  - {name: THJ3, lower: -0.2094, upper: 0.2094}
  - {name: THJ2, lower: -0.6981, upper: 0.6981}
  - {name: THJ1, lower: -0.2618, upper: 1.5708}
# The hardware's one tendon per finger drives J1 + J2; unloaded they move together: J1 = J2.
# MJCF: the equality constraints couple_FF ... couple_LF. Joint vectors keep both joints.
couplings:
  - {joint: FFJ1, follows: FFJ2}
  - {joint: MFJ1, follows: MFJ2}
  - {joint: RFJ1, follows: RFJ2}
  - {joint: LFJ1, follows: LFJ2}
# Held at these values for synthesis and simulation (Hand.spec adds an equality per joint); the
# joints stay in every joint vector.
held_joints:
  - {name: WRJ2, value: 0.0}
  - {name: WRJ1, value: 0.0}
fingers:
  index:
    joints: [FFJ4, FFJ3, FFJ2, FFJ1]
    contact_bodies: [ffknuckle, ffproximal, ffmiddle, ffdistal]
    tip_site: index_tip
  middle:
    joints: [MFJ4, MFJ3, MFJ2, MFJ1]
    contact_bodies: [mfknuckle, mfproximal, mfmiddle, mfdistal]
    tip_site: middle_tip
  ring:
    joints: [RFJ4, RFJ3, RFJ2, RFJ1]
    contact_bodies: [rfknuckle, rfproximal, rfmiddle, rfdistal]
    tip_site: ring_tip
  little:
    joints: [LFJ5, LFJ4, LFJ3, LFJ2, LFJ1]
    contact_bodies: [lfmetacarpal, lfknuckle, lfproximal, lfmiddle, lfdistal]
    tip_site: little_tip
  thumb:
    joints: [THJ5, THJ4, THJ3, THJ2, THJ1]
    contact_bodies: [thbase, thproximal, thhub, thmiddle, thdistal]
    tip_site: thumb_tip
palm_contact_bodies: [palm]
normalization:   # = the joint limits
  lower: [-0.5236, -0.6981, -0.3491, -0.2618, 0.0, 0.0, -0.3491, -0.2618, 0.0, 0.0, -0.3491, -0.2618, 0.0, 0.0, 0.0, -0.3491, -0.2618, 0.0, 0.0, -1.0472, 0.0, -0.2094, -0.6981, -0.2618]
  upper: [0.1745, 0.4887, 0.3491, 1.5708, 1.5708, 1.5708, 0.3491, 1.5708, 1.5708, 1.5708, 0.3491, 1.5708, 1.5708, 1.5708, 0.7854, 0.3491, 1.5708, 1.5708, 1.5708, 1.0472, 1.2217, 0.2094, 0.6981, 1.5708]
# Pads on the palmar side of the distal capsules (radius 8.5 mm, thumb 9.5 mm): pad +z = distal-link
# -y, pad x along the finger (link z), pad y across it.
tactile_sensors:
  - {finger: thumb, body: thdistal, pos: [0.0, -0.0095, 0.012], quat: [0.5, 0.5, -0.5, 0.5], size: [0.020, 0.016], thickness: 0.003}
  - {finger: index, body: ffdistal, pos: [0.0, -0.0085, 0.0125], quat: [0.5, 0.5, -0.5, 0.5], size: [0.018, 0.014], thickness: 0.003}
  - {finger: middle, body: mfdistal, pos: [0.0, -0.0085, 0.0125], quat: [0.5, 0.5, -0.5, 0.5], size: [0.018, 0.014], thickness: 0.003}
  - {finger: ring, body: rfdistal, pos: [0.0, -0.0085, 0.0125], quat: [0.5, 0.5, -0.5, 0.5], size: [0.018, 0.014], thickness: 0.003}
  - {finger: little, body: lfdistal, pos: [0.0, -0.0085, 0.0125], quat: [0.5, 0.5, -0.5, 0.5], size: [0.018, 0.014], thickness: 0.003}
