<!--
  seatrig: the mechanism of a horizontal (fore-aft, x) seat suspension with a seated body.

  Coordinates are the paper's (docs/model.md §1): every slide joint measures an absolute
  displacement along x except `head_slide`, which is the head/upper trunk relative to the
  backrest body part (q3 - q2).

    platform      mocap body: the vibration rig's table, driven by the floor motion q_s
    seat_frame    m1 on `seat_slide` (q1); the suspension forces act between it and the platform
    backrest_body m2 on `backrest_slide` (q2); joint spring/damper = hands k2, c2
    head_body     m3 on `head_slide` (q3 - q2); joint spring/damper = k23, c23
    tendon body_contact = q2 - q1; tendon spring/damper = k12, c12

  Masses, stiffnesses and dampings here are placeholders (value 1): seatrig.rig writes the
  values of seatrig.parameters into the spec before compiling, and refuses to compile if a
  placeholder was missed. Geoms carry no mass; they are for the picture only.
-->
<mujoco model="seat_rig">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81">
    <!-- the end stops are a force law, not contacts; nothing in the rig touches -->
    <flag contact="disable" constraint="disable"/>
  </option>

  <default>
    <default class="visual">
      <geom contype="0" conaffinity="0" density="0" group="1"/>
    </default>
    <default class="x_slide">
      <joint type="slide" axis="1 0 0" limited="false"/>
    </default>
  </default>

  <asset>
    <material name="steel" rgba="0.55 0.57 0.6 1"/>
    <material name="platform" rgba="0.25 0.3 0.38 1"/>
    <material name="seat_frame" rgba="0.85 0.45 0.1 1"/>
    <material name="cushion" rgba="0.15 0.15 0.17 1"/>
    <material name="body" rgba="0.35 0.55 0.8 1"/>
    <material name="skin" rgba="0.9 0.75 0.62 1"/>
    <material name="buffer" rgba="0.8 0.1 0.1 1"/>
    <material name="marker" rgba="1 0 1 1"/>
  </asset>

  <worldbody>
    <!-- static rig base -->
    <geom name="rig_base" class="visual" type="box" size="0.45 0.35 0.12" pos="0 0 0.12" material="steel"/>

    <!-- vibration table, moved kinematically to the prescribed floor displacement -->
    <body name="platform" mocap="true" pos="0 0 0.26">
      <geom name="platform_plate" class="visual" type="box" size="0.4 0.3 0.02" material="platform"/>
      <geom name="rail_left" class="visual" type="box" size="0.3 0.015 0.015" pos="0 0.16 0.035" material="steel"/>
      <geom name="rail_right" class="visual" type="box" size="0.3 0.015 0.015" pos="0 -0.16 0.035" material="steel"/>
      <!-- end-stop buffers: seatrig.rig places their faces at u = +/- q_C from the seat frame's lug -->
      <geom name="buffer_front" class="visual" type="box" size="0.01 0.03 0.03" pos="0.2 0 0.08" material="buffer"/>
      <geom name="buffer_rear" class="visual" type="box" size="0.01 0.03 0.03" pos="-0.2 0 0.08" material="buffer"/>
      <site name="spring_floor" pos="-0.38 -0.25 0.045" size="0.005"/>
      <site name="damper_floor" pos="0.38 -0.25 0.045" size="0.005"/>
      <camera name="follow" pos="0.05 -2.6 0.54" xyaxes="1 0 0 0 0 1" fovy="38"/>
    </body>

    <!-- seat upper frame m1 on its slide -->
    <body name="seat_frame" pos="0 0 0.32">
      <joint name="seat_slide" class="x_slide"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
      <geom name="seat_carriage" class="visual" type="box" size="0.22 0.2 0.02" material="seat_frame"/>
      <geom name="seat_lug" class="visual" type="box" size="0.01 0.02 0.03" pos="0 0 -0.0" material="seat_frame"/>
      <geom name="seat_pan" class="visual" type="box" size="0.22 0.22 0.04" pos="0 0 0.07" material="cushion"/>
      <geom name="backrest" class="visual" type="box" size="0.04 0.22 0.3" pos="-0.24 0 0.38" euler="0 -0.12 0" material="cushion"/>
      <geom name="deflection_marker" class="visual" type="box" size="0.012 0.012 0.012" pos="0 -0.225 0.0" material="marker"/>
      <site name="spring_seat" pos="-0.2 -0.25 -0.015" size="0.005"/>
      <site name="damper_seat" pos="0.2 -0.25 -0.015" size="0.005"/>
    </body>

    <!-- seated body: m2 rests against the backrest, m3 (head, upper trunk) above it -->
    <body name="backrest_body" pos="-0.08 0 0.55">
      <joint name="backrest_slide" class="x_slide" stiffness="1" damping="1"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
      <geom name="pelvis" class="visual" type="capsule" fromto="0 -0.1 0 0 0.1 0" size="0.1" material="body"/>
      <geom name="thighs" class="visual" type="capsule" fromto="0.02 0 -0.02 0.36 0 -0.02" size="0.08" material="body"/>
      <geom name="lower_trunk" class="visual" type="capsule" fromto="-0.03 0 0.02 -0.06 0 0.3" size="0.12" material="body"/>
      <body name="head_body" pos="-0.05 0 0.38">
        <joint name="head_slide" class="x_slide" stiffness="1" damping="1"/>
        <inertial pos="0 0 0.15" mass="1" diaginertia="1 1 1"/>
        <geom name="upper_trunk" class="visual" type="capsule" fromto="0 0 0 0.02 0 0.2" size="0.13" material="body"/>
        <geom name="head" class="visual" type="sphere" pos="0.04 0 0.42" size="0.1" material="skin"/>
      </body>
    </body>
  </worldbody>

  <tendon>
    <!-- the body's contact with the backrest: length q2 - q1 -->
    <fixed name="body_contact" stiffness="1" damping="1">
      <joint joint="backrest_slide" coef="1"/>
      <joint joint="seat_slide" coef="-1"/>
    </fixed>
    <!-- drawn only (no stiffness, no damping): the helical spring and the damper between
         the table and the seat frame, so the picture stretches with the deflection -->
    <spatial name="spring_drawn" width="0.012" rgba="0.9 0.85 0.2 1">
      <site site="spring_floor"/>
      <site site="spring_seat"/>
    </spatial>
    <spatial name="damper_drawn" width="0.018" rgba="0.2 0.2 0.2 1">
      <site site="damper_floor"/>
      <site site="damper_seat"/>
    </spatial>
  </tendon>
</mujoco>
