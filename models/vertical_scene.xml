<!-- seatrig: the stage around the vertical rig mechanism (floor, lights, cameras, visual settings). -->
<mujoco model="vertical_seat_rig_scene">
  <include file="vertical_rig.xml"/>

  <visual>
    <global offwidth="1920" offheight="1080" azimuth="90" elevation="-10"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
    <quality shadowsize="2048"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.8" rgb2="0.72 0.72 0.7" width="512" height="512"/>
    <material name="floor" texture="grid" texrepeat="8 8" reflectance="0.05"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.95 0.96 0.98" rgb2="0.7 0.75 0.8" width="256" height="256"/>
  </asset>

  <worldbody>
    <geom name="floor" class="visual" type="plane" size="4 4 0.05" material="floor"/>
    <light name="key" pos="1.5 -2 3" dir="-0.4 0.6 -1" directional="true" castshadow="true"/>
    <light name="fill" pos="-2 2 2.5" dir="0.5 -0.5 -1" directional="true" castshadow="false" diffuse="0.3 0.3 0.3"/>
    <camera name="side" pos="0.05 -2.6 0.8" xyaxes="1 0 0 0 0 1" fovy="38"/>
  </worldbody>
</mujoco>
