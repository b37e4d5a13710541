<!--
  Allegro Hand V4 (Wonik Robotics), right hand, 16 DoF - primitive-only model written for dexfactory.

  Where the numbers come from:
  - Kinematics (body offsets, knuckle quaternions, joint axes, joint ranges) and the box/capsule
    collider extents: MuJoCo Menagerie `wonik_allegro/right_hand.xml` (derived from Wonik's
    allegro_hand_description URDF, BSD). The menagerie palm frame is rotated here by the menagerie's
    own mounting quaternion (0 1 0 1)/sqrt2 so that this file's root frame is: +x along the fingers,
    +z out of the palm (the side the fingers close toward), +y toward the ring finger
    (thumb and index on -y). Only the knuckle bodies' pos/quat and the palm geoms change.
  - Link masses: Wonik allegro_hand_description URDF inertial masses (palm 0.4154 kg,
    link_0 0.0119, link_1 0.065, link_2 0.0355, link_3 0.0096, fingertip 0.0168,
    link_12 0.0176, link_13 0.0119, link_14 0.038, link_15 0.0388 kg); inertias follow from the
    collider shapes (geom `mass`), visuals have density 0.
  - Joint damping 0.1 N m s/rad, armature 0.001 kg m^2, frictionloss 0.001 N m: no identified
    values are published for the Allegro; these are the LEAP_Hand_Sim / menagerie-LEAP order of
    magnitude and keep kp = 5 close to critically damped at dt = 0.004 s.
  - Actuators: position servos kp 5, forcerange +-3 N m (DexGraspBench/Dexonomy convention for
    0.1 kg objects), ctrlrange = joint range.
  - Fingertip pad site `<finger>_tip`: on the palmar surface of the fingertip capsule.
  Colliders: group 3, contype/conaffinity 0 (scene assembly declares hand-object pairs).
  Visuals: group 1, primitives, density 0.
-->
<mujoco model="allegro_right">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="allegro">
      <joint axis="0 1 0" damping="0.1" armature="0.001" frictionloss="0.001"/>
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
      <default class="base">
        <joint axis="0 0 1" range="-0.47 0.47"/>
        <position ctrlrange="-0.47 0.47"/>
      </default>
      <default class="proximal">
        <joint range="-0.196 1.61"/>
        <position ctrlrange="-0.196 1.61"/>
      </default>
      <default class="medial">
        <joint range="-0.174 1.709"/>
        <position ctrlrange="-0.174 1.709"/>
      </default>
      <default class="distal">
        <joint range="-0.227 1.618"/>
        <position ctrlrange="-0.227 1.618"/>
      </default>
      <default class="thumb_base">
        <joint axis="-1 0 0" range="0.263 1.396"/>
        <position ctrlrange="0.263 1.396"/>
      </default>
      <default class="thumb_proximal">
        <joint axis="0 0 1" range="-0.105 1.163"/>
        <position ctrlrange="-0.105 1.163"/>
      </default>
      <default class="thumb_medial">
        <joint range="-0.189 1.644"/>
        <position ctrlrange="-0.189 1.644"/>
      </default>
      <default class="thumb_distal">
        <joint range="-0.162 1.719"/>
        <position ctrlrange="-0.162 1.719"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- Root: origin at the middle-finger knuckle, +x fingers, +z palm normal. No joint. -->
    <body name="palm" childclass="allegro">
      <geom name="palm_col" class="col" size="0.0475 0.0565 0.0204" pos="-0.0475 0 -0.0093" mass="0.4154"/>
      <geom name="palm_vis" class="vis" size="0.0475 0.0565 0.0204" pos="-0.0475 0 -0.0093"/>

      <!-- Index (first) finger: link lengths 0.0164 / 0.054 / 0.0384 / tip -->
      <body name="ff_base" pos="-0.001542 -0.0435 0" quat="0.030844 0.706434 -0.030844 0.706434">
        <joint name="ffj0" class="base"/>
        <geom name="ff_base_col" class="col" size="0.0098 0.01375 0.0082" pos="0 0 0.0082" mass="0.0119"/>
        <geom class="vis" size="0.0098 0.01375 0.0082" pos="0 0 0.0082"/>
        <body name="ff_proximal" pos="0 0 0.0164">
          <joint name="ffj1" class="proximal"/>
          <geom name="ff_proximal_col" class="col" size="0.0098 0.01375 0.027" pos="0 0 0.027" mass="0.065"/>
          <geom class="vis" size="0.0098 0.01375 0.027" pos="0 0 0.027"/>
          <body name="ff_medial" pos="0 0 0.054">
            <joint name="ffj2" class="medial"/>
            <geom name="ff_medial_col" class="col" size="0.0098 0.01375 0.0192" pos="0 0 0.0192" mass="0.0355"/>
            <geom class="vis" size="0.0098 0.01375 0.0192" pos="0 0 0.0192"/>
            <body name="ff_distal" pos="0 0 0.0384">
              <joint name="ffj3" class="distal"/>
              <geom name="ff_distal_col" class="col" size="0.0098 0.01375 0.008" pos="0 0 0.008" mass="0.0096"/>
              <geom class="vis" size="0.0098 0.01375 0.008" pos="0 0 0.008"/>
              <geom name="ff_tip_col" class="col_tip" size="0.012 0.01" pos="0 0 0.019" mass="0.0168"/>
              <geom class="vis_tip" size="0.012 0.01" pos="0 0 0.019"/>
              <site name="index_tip" pos="0.012 0 0.024"/>
            </body>
          </body>
        </body>
      </body>

      <!-- Middle finger -->
      <body name="mf_base" pos="0.0007 0 0" quat="0 0.707107 0 0.707107">
        <joint name="mfj0" class="base"/>
        <geom name="mf_base_col" class="col" size="0.0098 0.01375 0.0082" pos="0 0 0.0082" mass="0.0119"/>
        <geom class="vis" size="0.0098 0.01375 0.0082" pos="0 0 0.0082"/>
        <body name="mf_proximal" pos="0 0 0.0164">
          <joint name="mfj1" class="proximal"/>
          <geom name="mf_proximal_col" class="col" size="0.0098 0.01375 0.027" pos="0 0 0.027" mass="0.065"/>
          <geom class="vis" size="0.0098 0.01375 0.027" pos="0 0 0.027"/>
          <body name="mf_medial" pos="0 0 0.054">
            <joint name="mfj2" class="medial"/>
            <geom name="mf_medial_col" class="col" size="0.0098 0.01375 0.0192" pos="0 0 0.0192" mass="0.0355"/>
            <geom class="vis" size="0.0098 0.01375 0.0192" pos="0 0 0.0192"/>
            <body name="mf_distal" pos="0 0 0.0384">
              <joint name="mfj3" class="distal"/>
              <geom name="mf_distal_col" class="col" size="0.0098 0.01375 0.008" pos="0 0 0.008" mass="0.0096"/>
              <geom class="vis" size="0.0098 0.01375 0.008" pos="0 0 0.008"/>
              <geom name="mf_tip_col" class="col_tip" size="0.012 0.01" pos="0 0 0.019" mass="0.0168"/>
              <geom class="vis_tip" size="0.012 0.01" pos="0 0 0.019"/>
              <site name="middle_tip" pos="0.012 0 0.024"/>
            </body>
          </body>
        </body>
      </body>

      <!-- Ring finger -->
      <body name="rf_base" pos="-0.001542 0.0435 0" quat="-0.030844 0.706434 0.030844 0.706434">
        <joint name="rfj0" class="base"/>
        <geom name="rf_base_col" class="col" size="0.0098 0.01375 0.0082" pos="0 0 0.0082" mass="0.0119"/>
        <geom class="vis" size="0.0098 0.01375 0.0082" pos="0 0 0.0082"/>
        <body name="rf_proximal" pos="0 0 0.0164">
          <joint name="rfj1" class="proximal"/>
          <geom name="rf_proximal_col" class="col" size="0.0098 0.01375 0.027" pos="0 0 0.027" mass="0.065"/>
          <geom class="vis" size="0.0098 0.01375 0.027" pos="0 0 0.027"/>
          <body name="rf_medial" pos="0 0 0.054">
            <joint name="rfj2" class="medial"/>
            <geom name="rf_medial_col" class="col" size="0.0098 0.01375 0.0192" pos="0 0 0.0192" mass="0.0355"/>
            <geom class="vis" size="0.0098 0.01375 0.0192" pos="0 0 0.0192"/>
            <body name="rf_distal" pos="0 0 0.0384">
              <joint name="rfj3" class="distal"/>
              <geom name="rf_distal_col" class="col" size="0.0098 0.01375 0.008" pos="0 0 0.008" mass="0.0096"/>
              <geom class="vis" size="0.0098 0.01375 0.008" pos="0 0 0.008"/>
              <geom name="rf_tip_col" class="col_tip" size="0.012 0.01" pos="0 0 0.019" mass="0.0168"/>
              <geom class="vis_tip" size="0.012 0.01" pos="0 0 0.019"/>
              <site name="ring_tip" pos="0.012 0 0.024"/>
            </body>
          </body>
        </body>
      </body>

      <!-- Thumb: mounted under the palm near the wrist, index side -->
      <body name="th_base" pos="-0.045987 -0.019333 -0.0182" quat="0.706434 0.706434 -0.030844 -0.030844">
        <joint name="thj0" class="thumb_base"/>
        <geom name="th_base_col" class="col" size="0.0179 0.017 0.02275" pos="-0.0179 0.009 0.0145" mass="0.0176"/>
        <geom class="vis" size="0.0179 0.017 0.02275" pos="-0.0179 0.009 0.0145"/>
        <body name="th_proximal" pos="-0.027 0.005 0.0399">
          <joint name="thj1" class="thumb_proximal"/>
          <geom name="th_proximal_col" class="col" size="0.0098 0.01375 0.00885" pos="0 0 0.00885" mass="0.0119"/>
          <geom class="vis" size="0.0098 0.01375 0.00885" pos="0 0 0.00885"/>
          <body name="th_medial" pos="0 0 0.0177">
            <joint name="thj2" class="thumb_medial"/>
            <geom name="th_medial_col" class="col" size="0.0098 0.01375 0.0257" pos="0 0 0.0257" mass="0.038"/>
            <geom class="vis" size="0.0098 0.01375 0.0257" pos="0 0 0.0257"/>
            <body name="th_distal" pos="0 0 0.0514">
              <joint name="thj3" class="thumb_distal"/>
              <geom name="th_distal_col" class="col" size="0.0098 0.01375 0.0157" pos="0 0 0.0157" mass="0.0388"/>
              <geom class="vis" size="0.0098 0.01375 0.0157" pos="0 0 0.0157"/>
              <geom name="th_tip_col" class="col_tip" size="0.012 0.008" pos="0 0 0.035" mass="0.0168"/>
              <geom class="vis_tip" size="0.012 0.008" pos="0 0 0.035"/>
              <site name="thumb_tip" pos="0.012 0 0.039"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="ffa0" joint="ffj0" class="base"/>
    <position name="ffa1" joint="ffj1" class="proximal"/>
    <position name="ffa2" joint="ffj2" class="medial"/>
    <position name="ffa3" joint="ffj3" class="distal"/>
    <position name="mfa0" joint="mfj0" class="base"/>
    <position name="mfa1" joint="mfj1" class="proximal"/>
    <position name="mfa2" joint="mfj2" class="medial"/>
    <position name="mfa3" joint="mfj3" class="distal"/>
    <position name="rfa0" joint="rfj0" class="base"/>
    <position name="rfa1" joint="rfj1" class="proximal"/>
    <position name="rfa2" joint="rfj2" class="medial"/>
    <position name="rfa3" joint="rfj3" class="distal"/>
    <position name="tha0" joint="thj0" class="thumb_base"/>
    <position name="tha1" joint="thj1" class="thumb_proximal"/>
    <position name="tha2" joint="thj2" class="thumb_medial"/>
    <position name="tha3" joint="thj3" class="thumb_distal"/>
  </actuator>
</mujoco>
