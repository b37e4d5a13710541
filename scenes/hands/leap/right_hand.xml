<!--
  LEAP Hand (CMU, Shaw et al., RSS 2023), right hand, 16 DoF - primitive-only model written for dexfactory.

  Where the numbers come from:
  - Kinematics (body offsets and quaternions, joint axes, joint ranges), link masses and the
    box collider extents: MuJoCo Menagerie `leap_hand/right_hand.xml` (derived from the dexsuite
    dex-urdf LEAP right-hand URDF, MIT). The menagerie palm (URDF `palm_lower`) frame is rotated
    here by the menagerie's mounting quaternion (0 1 0 0) so that this file's root frame is:
    +x along the fingers, +z out of the palm (the side the fingers close toward), +y toward the
    ring finger (thumb and index on -y). Only the first bodies of each finger and the palm geoms
    change; the origin stays at the URDF `palm_lower` origin (index-finger knuckle line).
  - Link masses (URDF after drake fix_inertia): palm 0.237 kg, mcp/base 0.044, pip/proximal 0.032,
    dip/medial 0.037, fingertip/distal 0.016; thumb 0.032 / 0.003 / 0.038 / 0.049. Inertias follow
    from the collider shapes (geom `mass`); visuals have density 0.
  - Fingertip: the rubber tip is a capsule (radius 0.011); distal joint to tip end 0.049 m
    (thumb 0.059 m), matching the `*_tip_head` frames of the LEAP URDFs used for IK
    ((0, -0.048, 0.015) and thumb (0, -0.06, -0.015) in the distal frame; recalled, the menagerie
    file itself has the tip only as a mesh) and the menagerie distal collider extents.
  - Joint damping 0.1 N m s/rad, armature 0.001 kg m^2 (LEAP_Hand_Sim / IsaacLab LEAP config values),
    frictionloss 0.001 N m (menagerie).
  - Actuators: position servos kp 5, forcerange +-3 N m (DexGraspBench/Dexonomy convention for
    0.1 kg objects; the real LEAP runs Dynamixel XC330 current-limited PD), ctrlrange = joint range.
  - Fingertip pad site `<finger>_tip`: on the palmar surface of the fingertip capsule.
  Colliders: group 3, contype/conaffinity 0 (scene assembly declares hand-object pairs).
  Visuals: group 1, primitives, density 0.
-->
<mujoco model="leap_right">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="leap">
      <joint axis="0 0 -1" damping="0.1" armature="0.001" frictionloss="0.001"/>
      <position kp="5" forcerange="-3 3"/>
      <site group="4" size="0.003" rgba="1 0.2 0.2 1"/>
      <default class="col">
        <geom group="3" contype="0" conaffinity="0" type="box" rgba="0.8 0.3 0.3 0.4"/>
        <default class="col_tip">
          <geom type="capsule"/>
        </default>
      </default>
      <default class="vis">
        <geom group="1" contype="0" conaffinity="0" density="0" type="box" rgba="0.15 0.15 0.15 1"/>
        <default class="vis_tip">
          <geom type="capsule" rgba="0.95 0.95 0.95 1"/>
        </default>
      </default>
      <default class="mcp">
        <joint range="-0.314 2.23"/>
        <position ctrlrange="-0.314 2.23"/>
      </default>
      <default class="rot">
        <joint range="-1.047 1.047"/>
        <position ctrlrange="-1.047 1.047"/>
      </default>
      <default class="pip">
        <joint range="-0.506 1.885"/>
        <position ctrlrange="-0.506 1.885"/>
      </default>
      <default class="dip">
        <joint range="-0.366 2.042"/>
        <position ctrlrange="-0.366 2.042"/>
      </default>
      <default class="thumb_cmc">
        <joint range="-0.349 2.094"/>
        <position ctrlrange="-0.349 2.094"/>
      </default>
      <default class="thumb_axl">
        <joint range="-0.349 2.094"/>
        <position ctrlrange="-0.349 2.094"/>
      </default>
      <default class="thumb_mcp">
        <joint range="-0.47 2.443"/>
        <position ctrlrange="-0.47 2.443"/>
      </default>
      <default class="thumb_ipl">
        <joint range="-1.34 1.88"/>
        <position ctrlrange="-1.34 1.88"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- Root: URDF palm_lower origin, +x fingers, +z palm normal. No joint. -->
    <body name="palm" childclass="leap">
      <geom name="palm_knuckle_col" class="col" size="0.011 0.058 0.017" pos="-0.009 0.037 0.011" mass="0.06"/>
      <geom name="palm_main_col" class="col" size="0.020 0.058 0.023" pos="-0.040 0.033 0.0115" mass="0.10"/>
      <geom name="palm_heel_col" class="col" size="0.021 0.026 0.023" pos="-0.081 0.053 0.0115" mass="0.077"/>
      <geom class="vis" size="0.011 0.058 0.017" pos="-0.009 0.037 0.011"/>
      <geom class="vis" size="0.020 0.058 0.023" pos="-0.040 0.033 0.0115"/>
      <geom class="vis" size="0.021 0.026 0.023" pos="-0.081 0.053 0.0115"/>

      <!-- Index finger: mcp (flex) -> rot (abduction) -> pip -> dip -->
      <body name="if_bs" pos="-0.007 -0.023 0.0187" quat="-0.5 0.500003 0.499997 0.5">
        <joint name="if_mcp" class="mcp"/>
        <geom name="if_bs_col" class="col" size="0.014 0.02 0.01" pos="-0.027 0.042 0.015" mass="0.032"/>
        <geom name="if_bs_plate_col" class="col" size="0.01 0.003 0.017" pos="0 0.018 0.0147" mass="0.012"/>
        <geom class="vis" size="0.014 0.02 0.01" pos="-0.027 0.042 0.015"/>
        <geom class="vis" size="0.01 0.003 0.017" pos="0 0.018 0.0147"/>
        <body name="if_px" pos="-0.0122 0.0381 0.0145" quat="0.500003 -0.5 -0.499997 0.5">
          <joint name="if_rot" class="rot"/>
          <geom name="if_px_col" class="col" size="0.017 0.013 0.011" pos="0.0075 -0.0002 -0.011" mass="0.032"/>
          <geom class="vis" size="0.017 0.013 0.011" pos="0.0075 -0.0002 -0.011"/>
          <body name="if_md" pos="0.015 0.0143 -0.013" quat="0.500003 0.5 -0.5 0.499997">
            <joint name="if_pip" class="pip"/>
            <geom name="if_md_col" class="col" size="0.017 0.011 0.013" pos="0.0075 -0.035 0.015" mass="0.025"/>
            <geom name="if_md_plate_col" class="col" size="0.01 0.002 0.017" pos="0 -0.016 0.015" mass="0.012"/>
            <geom class="vis" size="0.017 0.011 0.013" pos="0.0075 -0.035 0.015"/>
            <geom class="vis" size="0.01 0.002 0.017" pos="0 -0.016 0.015"/>
            <body name="if_ds" pos="0 -0.0361 0.0002">
              <joint name="if_dip" class="dip"/>
              <geom name="if_ds_col" class="col" size="0.01 0.006 0.015" pos="0 -0.010 0.015" mass="0.008"/>
              <geom name="if_tip_col" class="col_tip" size="0.011" fromto="0 -0.016 0.015 0 -0.038 0.015" mass="0.008"/>
              <geom class="vis" size="0.01 0.006 0.015" pos="0 -0.010 0.015"/>
              <geom class="vis_tip" size="0.011" fromto="0 -0.016 0.015 0 -0.038 0.015"/>
              <site name="index_tip" pos="-0.011 -0.032 0.015"/>
            </body>
          </body>
        </body>
      </body>

      <!-- Middle finger -->
      <body name="mf_bs" pos="-0.0071 0.0224 0.0187" quat="-0.5 0.500003 0.499997 0.5">
        <joint name="mf_mcp" class="mcp"/>
        <geom name="mf_bs_col" class="col" size="0.014 0.02 0.01" pos="-0.027 0.042 0.015" mass="0.032"/>
        <geom name="mf_bs_plate_col" class="col" size="0.01 0.003 0.017" pos="0 0.018 0.0147" mass="0.012"/>
        <geom class="vis" size="0.014 0.02 0.01" pos="-0.027 0.042 0.015"/>
        <geom class="vis" size="0.01 0.003 0.017" pos="0 0.018 0.0147"/>
        <body name="mf_px" pos="-0.0122 0.0381 0.0145" quat="0.500003 -0.5 -0.499997 0.5">
          <joint name="mf_rot" class="rot"/>
          <geom name="mf_px_col" class="col" size="0.017 0.013 0.011" pos="0.0075 -0.0002 -0.011" mass="0.032"/>
          <geom class="vis" size="0.017 0.013 0.011" pos="0.0075 -0.0002 -0.011"/>
          <body name="mf_md" pos="0.015 0.0143 -0.013" quat="0.500003 0.5 -0.5 0.499997">
            <joint name="mf_pip" class="pip"/>
            <geom name="mf_md_col" class="col" size="0.017 0.011 0.013" pos="0.0075 -0.035 0.015" mass="0.025"/>
            <geom name="mf_md_plate_col" class="col" size="0.01 0.002 0.017" pos="0 -0.016 0.015" mass="0.012"/>
            <geom class="vis" size="0.017 0.011 0.013" pos="0.0075 -0.035 0.015"/>
            <geom class="vis" size="0.01 0.002 0.017" pos="0 -0.016 0.015"/>
            <body name="mf_ds" pos="0 -0.0361 0.0002">
              <joint name="mf_dip" class="dip"/>
              <geom name="mf_ds_col" class="col" size="0.01 0.006 0.015" pos="0 -0.010 0.015" mass="0.008"/>
              <geom name="mf_tip_col" class="col_tip" size="0.011" fromto="0 -0.016 0.015 0 -0.038 0.015" mass="0.008"/>
              <geom class="vis" size="0.01 0.006 0.015" pos="0 -0.010 0.015"/>
              <geom class="vis_tip" size="0.011" fromto="0 -0.016 0.015 0 -0.038 0.015"/>
              <site name="middle_tip" pos="-0.011 -0.032 0.015"/>
            </body>
          </body>
        </body>
      </body>

      <!-- Ring finger -->
      <body name="rf_bs" pos="-0.00709 0.0678 0.0187" quat="-0.5 0.500003 0.499997 0.5">
        <joint name="rf_mcp" class="mcp"/>
        <geom name="rf_bs_col" class="col" size="0.014 0.02 0.01" pos="-0.027 0.042 0.015" mass="0.032"/>
        <geom name="rf_bs_plate_col" class="col" size="0.01 0.003 0.017" pos="0 0.018 0.0147" mass="0.012"/>
        <geom class="vis" size="0.014 0.02 0.01" pos="-0.027 0.042 0.015"/>
        <geom class="vis" size="0.01 0.003 0.017" pos="0 0.018 0.0147"/>
        <body name="rf_px" pos="-0.0122 0.0381 0.0145" quat="0.500003 -0.5 -0.499997 0.5">
          <joint name="rf_rot" class="rot"/>
          <geom name="rf_px_col" class="col" size="0.017 0.013 0.011" pos="0.0075 -0.0002 -0.011" mass="0.032"/>
          <geom class="vis" size="0.017 0.013 0.011" pos="0.0075 -0.0002 -0.011"/>
          <body name="rf_md" pos="0.015 0.0143 -0.013" quat="0.500003 0.5 -0.5 0.499997">
            <joint name="rf_pip" class="pip"/>
            <geom name="rf_md_col" class="col" size="0.017 0.011 0.013" pos="0.0075 -0.035 0.015" mass="0.025"/>
            <geom name="rf_md_plate_col" class="col" size="0.01 0.002 0.017" pos="0 -0.016 0.015" mass="0.012"/>
            <geom class="vis" size="0.017 0.011 0.013" pos="0.0075 -0.035 0.015"/>
            <geom class="vis" size="0.01 0.002 0.017" pos="0 -0.016 0.015"/>
            <body name="rf_ds" pos="0 -0.03609 0.0002">
              <joint name="rf_dip" class="dip"/>
              <geom name="rf_ds_col" class="col" size="0.01 0.006 0.015" pos="0 -0.010 0.015" mass="0.008"/>
              <geom name="rf_tip_col" class="col_tip" size="0.011" fromto="0 -0.016 0.015 0 -0.038 0.015" mass="0.008"/>
              <geom class="vis" size="0.01 0.006 0.015" pos="0 -0.010 0.015"/>
              <geom class="vis_tip" size="0.011" fromto="0 -0.016 0.015 0 -0.038 0.015"/>
              <site name="ring_tip" pos="-0.011 -0.032 0.015"/>
            </body>
          </body>
        </body>
      </body>

      <!-- Thumb: cmc -> axl -> mcp -> ipl -->
      <body name="th_mp" pos="-0.0693 0.0012 0.0216" quat="0 0.707109 0 0.707105">
        <joint name="th_cmc" class="thumb_cmc"/>
        <geom name="th_mp_col" class="col" size="0.017 0.013 0.011" pos="-0.0075 -0.0002 -0.011" mass="0.032"/>
        <geom class="vis" size="0.017 0.013 0.011" pos="-0.0075 -0.0002 -0.011"/>
        <body name="th_bs" pos="0 0.0143 -0.013" quat="0.500003 0.5 -0.5 0.499997">
          <joint name="th_axl" class="thumb_axl"/>
          <geom name="th_bs_col" class="col" size="0.009 0.0165 0.002" pos="0 0 -0.0015" mass="0.003"/>
          <geom class="vis" size="0.009 0.0165 0.002" pos="0 0 -0.0015"/>
          <body name="th_px" pos="0 0.0145 -0.017" quat="0.707109 -0.707105 0 0">
            <joint name="th_mcp" class="thumb_mcp"/>
            <geom name="th_px_col" class="col" size="0.01 0.02 0.012" pos="0 0.0105 -0.014" mass="0.030"/>
            <geom name="th_px_plate_col" class="col" size="0.01 0.002 0.016" pos="0 0.031 -0.015" mass="0.008"/>
            <geom class="vis" size="0.01 0.02 0.012" pos="0 0.0105 -0.014"/>
            <geom class="vis" size="0.01 0.002 0.016" pos="0 0.031 -0.015"/>
            <body name="th_ds" pos="0 0.0466 0.0002" quat="1.32679e-06 0 0 1">
              <joint name="th_ipl" class="thumb_ipl"/>
              <geom name="th_ds_col" class="col" size="0.01 0.013 0.012" pos="0 -0.006 -0.015" mass="0.035"/>
              <geom name="th_tip_col" class="col_tip" size="0.011" fromto="0 -0.024 -0.015 0 -0.048 -0.015" mass="0.014"/>
              <geom class="vis" size="0.01 0.013 0.012" pos="0 -0.006 -0.015"/>
              <geom class="vis_tip" size="0.011" fromto="0 -0.024 -0.015 0 -0.048 -0.015"/>
              <site name="thumb_tip" pos="-0.011 -0.042 -0.015"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="if_mcp_act" joint="if_mcp" class="mcp"/>
    <position name="if_rot_act" joint="if_rot" class="rot"/>
    <position name="if_pip_act" joint="if_pip" class="pip"/>
    <position name="if_dip_act" joint="if_dip" class="dip"/>
    <position name="mf_mcp_act" joint="mf_mcp" class="mcp"/>
    <position name="mf_rot_act" joint="mf_rot" class="rot"/>
    <position name="mf_pip_act" joint="mf_pip" class="pip"/>
    <position name="mf_dip_act" joint="mf_dip" class="dip"/>
    <position name="rf_mcp_act" joint="rf_mcp" class="mcp"/>
    <position name="rf_rot_act" joint="rf_rot" class="rot"/>
    <position name="rf_pip_act" joint="rf_pip" class="pip"/>
    <position name="rf_dip_act" joint="rf_dip" class="dip"/>
    <position name="th_cmc_act" joint="th_cmc" class="thumb_cmc"/>
    <position name="th_axl_act" joint="th_axl" class="thumb_axl"/>
    <position name="th_mcp_act" joint="th_mcp" class="thumb_mcp"/>
    <position name="th_ipl_act" joint="th_ipl" class="thumb_ipl"/>
  </actuator>
</mujoco>
