<!-- The full-size humanoid on a flat floor, with light and a tracking camera. -->
<mujoco model="ginga_h_floor">
  <include file="../models/ginga_h/ginga_h.xml"/>
  <visual>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.6 0.6 0.6"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3" width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" condim="3" friction="0.9 0.01 0.001"/>
    <camera name="front" pos="3.5 0 1.2" xyaxes="0 1 0 -0.3 0 1" mode="trackcom"/>
  </worldbody>
</mujoco>
