<!--
  Shadow Dexterous Hand (Shadow Robot Company, E-series), right hand, 24 joints (2 wrist, 22 hand)
  - primitive-only model written for dexfactory.

  Where the numbers come from:
  - Kinematics (link offsets, knuckle positions, joint axes and ranges) and the link masses: the
    Shadow hand's published description (sr_common URDF) as MuJoCo Menagerie `shadow_hand/right_hand.xml`
    writes it; read as a reference, this file is our own. Links below the wrist keep that file's
    frames (link z along the finger, x the flexion axis, -y the palmar side); the root `forearm`
    is this project's hand frame: +x along the fingers, +z out of the palm (the side the fingers
    close toward), +y toward the little finger (thumb and index on -y). Origin: the palm link's
    origin at the wrist end of the palm.
  - Colliders: capsules for the phalanges, boxes for palm / metacarpal / knuckles / wrist, spheres
    on the thumb base and hub, in place of the menagerie meshes (distal capsules 26.5 mm long incl.
    caps, thumb distal 28 mm: the published phalanx lengths).
  - Coupling: the hardware drives J1 and J2 of each finger with one tendon (J0 = J1 + J2); in free
    motion the two stay equal. Modelled as an equality J1 = J2 (`couple_*`); each distal joint
    still has its position servo, whose target hand.yaml's `couplings` sets from the middle joint.
  - Wrist: WRJ2 (radial/ulnar) and WRJ1 (flexion) are real joints here; hand.yaml `held_joints`
    holds them at 0 for synthesis (an equality added by `Hand.spec`), the record keeps all 24.
  - Joint damping 0.1 N m s/rad, armature 0.001 kg m^2, frictionloss 0.001 N m (the Allegro/LEAP
    values of this project: kp = 5 stays close to critically damped at dt = 0.004 s on these links).
  - Actuators: position servos, one per joint, in joint order; gains from hand.yaml.
  - Fingertip pad site `<finger>_tip`: on the palmar (-y) surface of the distal capsule.
  Colliders: group 3, contype/conaffinity 0 (scene assembly declares hand-object pairs).
  Visuals: group 1, primitives, density 0.
-->
<mujoco model="shadow_right">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="shadow">
      <joint axis="1 0 0" damping="0.1" armature="0.001" frictionloss="0.001"/>
      <position kp="5" forcerange="-3 3"/>
      <site group="4" size="0.003" rgba="1 0.2 0.2 1"/>
      <default class="col">
        <geom group="3" contype="0" conaffinity="0" type="box" rgba="0.8 0.3 0.3 0.4"/>
        <default class="col_tip">
          <geom type="capsule"/>
        </default>
      </default>
      <default class="vis">
        <geom group="1" contype="0" conaffinity="0" density="0" type="box" rgba="0.2 0.2 0.2 1"/>
        <default class="vis_tip">
          <geom type="capsule" rgba="0.9 0.9 0.9 1"/>
        </default>
      </default>
      <default class="wrist_y">
        <joint axis="0 1 0" range="-0.5236 0.1745" damping="0.5"/>
        <position ctrlrange="-0.5236 0.1745"/>
      </default>
      <default class="wrist_x">
        <joint range="-0.6981 0.4887" damping="0.5"/>
        <position ctrlrange="-0.6981 0.4887"/>
      </default>
      <default class="knuckle">
        <joint axis="0 -1 0" range="-0.3491 0.3491"/>
        <position ctrlrange="-0.3491 0.3491"/>
      </default>
      <default class="proximal">
        <joint range="-0.2618 1.5708"/>
        <position ctrlrange="-0.2618 1.5708"/>
      </default>
      <default class="middle_distal">
        <joint range="0 1.5708"/>
        <position ctrlrange="0 1.5708"/>
      </default>
      <default class="metacarpal">
        <joint axis="0.573576 0 0.819152" range="0 0.7854"/>
        <position ctrlrange="0 0.7854"/>
      </default>
      <default class="thbase">
        <joint axis="0 0 -1" range="-1.0472 1.0472"/>
        <position ctrlrange="-1.0472 1.0472"/>
      </default>
      <default class="thproximal">
        <joint range="0 1.2217"/>
        <position ctrlrange="0 1.2217"/>
      </default>
      <default class="thhub">
        <joint range="-0.2094 0.2094"/>
        <position ctrlrange="-0.2094 0.2094"/>
      </default>
      <default class="thmiddle">
        <joint axis="0 -1 0" range="-0.6981 0.6981"/>
        <position ctrlrange="-0.6981 0.6981"/>
      </default>
      <default class="thdistal">
        <joint range="-0.2618 1.5708"/>
        <position ctrlrange="-0.2618 1.5708"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- Root: the hand frame (+x fingers, +z palm normal), a forearm stub behind the wrist. No joint. -->
    <body name="forearm" childclass="shadow">
      <geom name="forearm_col" class="col" size="0.03 0.03 0.025" pos="-0.08 0 0" mass="0.5"/>
      <geom class="vis" size="0.03 0.03 0.025" pos="-0.08 0 0"/>
      <!-- Below here: the link frames of the Shadow description (z toward the fingertips). -->
      <body name="wrist" pos="-0.034 0 0" quat="-0.5 0.5 -0.5 0.5">
        <joint name="WRJ2" class="wrist_y"/>
        <geom name="wrist_col" class="col" size="0.03 0.0135 0.0135" pos="0 0 0.012" mass="0.1"/>
        <geom class="vis" size="0.03 0.0135 0.0135" pos="0 0 0.012"/>
        <body name="palm" pos="0 0 0.034">
          <joint name="WRJ1" class="wrist_x"/>
          <geom name="palm_col" class="col" size="0.032 0.011 0.047" pos="0.01 0 0.047" mass="0.3"/>
          <geom class="vis" size="0.032 0.011 0.047" pos="0.01 0 0.047"/>
          <!-- index finger -->
          <body name="ffknuckle" pos="0.033 0 0.095">
            <joint name="FFJ4" class="knuckle"/>
            <geom name="ffknuckle_col" class="col" size="0.008 0.008 0.006" mass="0.008"/>
            <geom class="vis" size="0.008 0.008 0.006"/>
            <body name="ffproximal">
              <joint name="FFJ3" class="proximal"/>
              <geom name="ffproximal_col" class="col" type="capsule" size="0.009 0.02" pos="0 0 0.025" mass="0.03"/>
              <geom class="vis" type="capsule" size="0.009 0.02" pos="0 0 0.025"/>
              <body name="ffmiddle" pos="0 0 0.045">
                <joint name="FFJ2" class="middle_distal"/>
                <geom name="ffmiddle_col" class="col" type="capsule" size="0.009 0.0125" pos="0 0 0.0125" mass="0.017"/>
                <geom class="vis" type="capsule" size="0.009 0.0125" pos="0 0 0.0125"/>
                <body name="ffdistal" pos="0 0 0.025">
                  <joint name="FFJ1" class="middle_distal"/>
                  <geom name="ffdistal_col" class="col_tip" size="0.0085 0.0055" pos="0 0 0.0125" mass="0.013"/>
                  <geom class="vis_tip" size="0.0085 0.0055" pos="0 0 0.0125"/>
                  <site name="index_tip" pos="0 -0.0085 0.016"/>
                </body>
              </body>
            </body>
          </body>
          <!-- middle finger -->
          <body name="mfknuckle" pos="0.011 0 0.099">
            <joint name="MFJ4" class="knuckle"/>
            <geom name="mfknuckle_col" class="col" size="0.008 0.008 0.006" mass="0.008"/>
            <geom class="vis" size="0.008 0.008 0.006"/>
            <body name="mfproximal">
              <joint name="MFJ3" class="proximal"/>
              <geom name="mfproximal_col" class="col" type="capsule" size="0.009 0.02" pos="0 0 0.025" mass="0.03"/>
              <geom class="vis" type="capsule" size="0.009 0.02" pos="0 0 0.025"/>
              <body name="mfmiddle" pos="0 0 0.045">
                <joint name="MFJ2" class="middle_distal"/>
                <geom name="mfmiddle_col" class="col" type="capsule" size="0.009 0.0125" pos="0 0 0.0125" mass="0.017"/>
                <geom class="vis" type="capsule" size="0.009 0.0125" pos="0 0 0.0125"/>
                <body name="mfdistal" pos="0 0 0.025">
                  <joint name="MFJ1" class="middle_distal"/>
                  <geom name="mfdistal_col" class="col_tip" size="0.0085 0.0055" pos="0 0 0.0125" mass="0.013"/>
                  <geom class="vis_tip" size="0.0085 0.0055" pos="0 0 0.0125"/>
                  <site name="middle_tip" pos="0 -0.0085 0.016"/>
                </body>
              </body>
            </body>
          </body>
          <!-- ring finger -->
          <body name="rfknuckle" pos="-0.011 0 0.095">
            <joint name="RFJ4" class="knuckle" axis="0 1 0"/>
            <geom name="rfknuckle_col" class="col" size="0.008 0.008 0.006" mass="0.008"/>
            <geom class="vis" size="0.008 0.008 0.006"/>
            <body name="rfproximal">
              <joint name="RFJ3" class="proximal"/>
              <geom name="rfproximal_col" class="col" type="capsule" size="0.009 0.02" pos="0 0 0.025" mass="0.03"/>
              <geom class="vis" type="capsule" size="0.009 0.02" pos="0 0 0.025"/>
              <body name="rfmiddle" pos="0 0 0.045">
                <joint name="RFJ2" class="middle_distal"/>
                <geom name="rfmiddle_col" class="col" type="capsule" size="0.009 0.0125" pos="0 0 0.0125" mass="0.017"/>
                <geom class="vis" type="capsule" size="0.009 0.0125" pos="0 0 0.0125"/>
                <body name="rfdistal" pos="0 0 0.025">
                  <joint name="RFJ1" class="middle_distal"/>
                  <geom name="rfdistal_col" class="col_tip" size="0.0085 0.0055" pos="0 0 0.0125" mass="0.013"/>
                  <geom class="vis_tip" size="0.0085 0.0055" pos="0 0 0.0125"/>
                  <site name="ring_tip" pos="0 -0.0085 0.016"/>
                </body>
              </body>
            </body>
          </body>
          <!-- little finger: the metacarpal (LFJ5) cups the ulnar side of the palm; its palmar face
               sits 3 mm behind the palm's at LFJ5 = 0, level with it 5 deg in (the safe range's start) -->
          <body name="lfmetacarpal" pos="-0.033 0 0.02071">
            <joint name="LFJ5" class="metacarpal"/>
            <geom name="lfmetacarpal_col" class="col" size="0.011 0.0095 0.025" pos="0.002 0.0015 0.033" mass="0.03"/>
            <geom class="vis" size="0.011 0.0095 0.025" pos="0.002 0.0015 0.033"/>
            <body name="lfknuckle" pos="0 0 0.06579">
              <joint name="LFJ4" class="knuckle" axis="0 1 0"/>
              <geom name="lfknuckle_col" class="col" size="0.008 0.008 0.006" mass="0.008"/>
              <geom class="vis" size="0.008 0.008 0.006"/>
              <body name="lfproximal">
                <joint name="LFJ3" class="proximal"/>
                <geom name="lfproximal_col" class="col" type="capsule" size="0.009 0.02" pos="0 0 0.025" mass="0.03"/>
                <geom class="vis" type="capsule" size="0.009 0.02" pos="0 0 0.025"/>
                <body name="lfmiddle" pos="0 0 0.045">
                  <joint name="LFJ2" class="middle_distal"/>
                  <geom name="lfmiddle_col" class="col" type="capsule" size="0.009 0.0125" pos="0 0 0.0125" mass="0.017"/>
                  <geom class="vis" type="capsule" size="0.009 0.0125" pos="0 0 0.0125"/>
                  <body name="lfdistal" pos="0 0 0.025">
                    <joint name="LFJ1" class="middle_distal"/>
                    <geom name="lfdistal_col" class="col_tip" size="0.0085 0.0055" pos="0 0 0.0125" mass="0.013"/>
                    <geom class="vis_tip" size="0.0085 0.0055" pos="0 0 0.0125"/>
                    <site name="little_tip" pos="0 -0.0085 0.016"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
          <!-- thumb: base on the palm's radial side, tilted 45 deg about the finger axis -->
          <body name="thbase" pos="0.034 -0.00858 0.029" quat="0.92388 0 0.382683 0">
            <joint name="THJ5" class="thbase"/>
            <geom name="thbase_col" class="col" type="sphere" size="0.011" mass="0.01"/>
            <geom class="vis" type="sphere" size="0.011"/>
            <body name="thproximal">
              <joint name="THJ4" class="thproximal"/>
              <geom name="thproximal_col" class="col" type="capsule" size="0.0105 0.009" pos="0 0 0.02" mass="0.04"/>
              <geom class="vis" type="capsule" size="0.0105 0.009" pos="0 0 0.02"/>
              <body name="thhub" pos="0 0 0.038">
                <joint name="THJ3" class="thhub"/>
                <geom name="thhub_col" class="col" type="sphere" size="0.01" mass="0.005"/>
                <geom class="vis" type="sphere" size="0.01"/>
                <body name="thmiddle">
                  <joint name="THJ2" class="thmiddle"/>
                  <geom name="thmiddle_col" class="col" type="capsule" size="0.0095 0.011" pos="0 0 0.016" mass="0.02"/>
                  <geom class="vis" type="capsule" size="0.0095 0.011" pos="0 0 0.016"/>
                  <body name="thdistal" pos="0 0 0.032" quat="0.707107 0 0 -0.707107">
                    <joint name="THJ1" class="thdistal"/>
                    <geom name="thdistal_col" class="col_tip" size="0.0095 0.0065" pos="0 0 0.012" mass="0.017"/>
                    <geom class="vis_tip" size="0.0095 0.0065" pos="0 0 0.012"/>
                    <site name="thumb_tip" pos="0 -0.0095 0.016"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <joint name="couple_FF" joint1="FFJ1" joint2="FFJ2" polycoef="0 1 0 0 0"/>
    <joint name="couple_MF" joint1="MFJ1" joint2="MFJ2" polycoef="0 1 0 0 0"/>
    <joint name="couple_RF" joint1="RFJ1" joint2="RFJ2" polycoef="0 1 0 0 0"/>
    <joint name="couple_LF" joint1="LFJ1" joint2="LFJ2" polycoef="0 1 0 0 0"/>
  </equality>

  <actuator>
    <position name="A_WRJ2" joint="WRJ2" class="wrist_y"/>
    <position name="A_WRJ1" joint="WRJ1" class="wrist_x"/>
    <position name="A_FFJ4" joint="FFJ4" class="knuckle"/>
    <position name="A_FFJ3" joint="FFJ3" class="proximal"/>
    <position name="A_FFJ2" joint="FFJ2" class="middle_distal"/>
    <position name="A_FFJ1" joint="FFJ1" class="middle_distal"/>
    <position name="A_MFJ4" joint="MFJ4" class="knuckle"/>
    <position name="A_MFJ3" joint="MFJ3" class="proximal"/>
    <position name="A_MFJ2" joint="MFJ2" class="middle_distal"/>
    <position name="A_MFJ1" joint="MFJ1" class="middle_distal"/>
    <position name="A_RFJ4" joint="RFJ4" class="knuckle"/>
    <position name="A_RFJ3" joint="RFJ3" class="proximal"/>
    <position name="A_RFJ2" joint="RFJ2" class="middle_distal"/>
    <position name="A_RFJ1" joint="RFJ1" class="middle_distal"/>
    <position name="A_LFJ5" joint="LFJ5" class="metacarpal"/>
    <position name="A_LFJ4" joint="LFJ4" class="knuckle"/>
    <position name="A_LFJ3" joint="LFJ3" class="proximal"/>
    <position name="A_LFJ2" joint="LFJ2" class="middle_distal"/>
    <position name="A_LFJ1" joint="LFJ1" class="middle_distal"/>
    <position name="A_THJ5" joint="THJ5" class="thbase"/>
    <position name="A_THJ4" joint="THJ4" class="thproximal"/>
    <position name="A_THJ3" joint="THJ3" class="thhub"/>
    <position name="A_THJ2" joint="THJ2" class="thmiddle"/>
    <position name="A_THJ1" joint="THJ1" class="thdistal"/>
  </actuator>
</mujoco>
