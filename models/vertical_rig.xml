<!--
  seatrig: the mechanism of a vertical (z) seat suspension on a laboratory vibration table,
  with an occupant on the cushion (docs/model.md §17).

    platform          mocap body: the table, moved to the prescribed platform displacement z_s
    seat_frame        the suspended seat (m_frame) on `seat_slide`, the equivalent vertical
                      guide of the suspension: qpos is its displacement from mid-stroke; the
                      spring, damper, buffers and friction act between it and the platform
    occupant_rigid    the occupant's mass that moves with the cushion (welded to the frame)
    occupant_a/_b     the occupant's sprung masses, each on its own slide relative to the seat
                      frame (in parallel on the cushion): joint stiffness/damping = the body's
                      k and c, springref = the static sag that carries the mass's weight

  Masses, stiffnesses and dampings here are placeholders (value 1): seatrig.vertical.rig
  writes the values of seatrig.vertical.parameters and of the chosen occupant into the spec
  before compiling (and deletes the sprung bodies an occupant does not have). Geoms carry no
  mass; they are for the picture only. Gravity acts (the spring's preload carries it).
-->
<mujoco model="vertical_seat_rig">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.80665">
    <!-- the end stops are a force law, not contacts; nothing in the rig touches -->
    <flag contact="disable" constraint="disable"/>
  </option>

  <default>
    <default class="visual">
      <geom contype="0" conaffinity="0" density="0" group="1"/>
    </default>
    <default class="z_slide">
      <joint type="slide" axis="0 0 1" limited="false"/>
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
  </asset>

  <worldbody>
    <geom name="rig_base" class="visual" type="box" size="0.45 0.35 0.12" pos="0 0 0.12" material="steel"/>

    <!-- vibration table, moved kinematically to the prescribed vertical displacement -->
    <body name="platform" mocap="true" pos="0 0 0.26">
      <geom name="platform_plate" class="visual" type="box" size="0.4 0.3 0.02" material="platform"/>
      <geom name="buffer_lower" class="visual" type="box" size="0.03 0.03 0.01" pos="0 -0.25 0.04" material="buffer"/>
      <site name="spring_floor" pos="-0.15 -0.25 0.02" size="0.005"/>
      <site name="damper_floor" pos="0.15 -0.25 0.02" size="0.005"/>
      <camera name="follow" pos="0.05 -2.6 0.54" xyaxes="1 0 0 0 0 1" fovy="38"/>
    </body>

    <!-- the suspended seat at mid-stroke on its vertical guide -->
    <body name="seat_frame" pos="0 0 0.46">
      <joint name="seat_slide" class="z_slide"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
      <geom name="seat_carriage" class="visual" type="box" size="0.22 0.2 0.02" material="seat_frame"/>
      <geom name="seat_pan" class="visual" type="box" size="0.22 0.22 0.04" pos="0 0 0.06" material="cushion"/>
      <site name="spring_seat" pos="-0.15 -0.25 -0.02" size="0.005"/>
      <site name="damper_seat" pos="0.15 -0.25 -0.02" size="0.005"/>
      <!-- the occupant: rigid part (thighs, pelvis) and sprung parts (trunk, head, viscera) -->
      <body name="occupant_rigid" pos="0 0 0.16">
        <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
        <geom name="pelvis" class="visual" type="capsule" fromto="0 -0.1 0 0 0.1 0" size="0.1" material="body"/>
        <geom name="thighs" class="visual" type="capsule" fromto="0.02 0 -0.02 0.36 0 -0.02" size="0.08" material="body"/>
      </body>
      <body name="occupant_a" pos="0 0 0.45">
        <joint name="occupant_a_slide" class="z_slide" stiffness="1" damping="1"/>
        <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
        <geom name="trunk" class="visual" type="capsule" fromto="0 0 -0.2 0 0 0.2" size="0.13" material="body"/>
        <geom name="head" class="visual" type="sphere" pos="0 0 0.35" size="0.1" material="skin"/>
      </body>
      <body name="occupant_b" pos="0.1 0 0.4">
        <joint name="occupant_b_slide" class="z_slide" stiffness="1" damping="1"/>
        <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
        <geom name="viscera" class="visual" type="sphere" size="0.08" material="body"/>
      </body>
    </body>
  </worldbody>

  <tendon>
    <!-- drawn only (no stiffness, no damping): the spring and the damper -->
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
