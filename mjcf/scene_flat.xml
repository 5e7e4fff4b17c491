<!-- The Laikago on flat, infinite ground: the scene of the demo, the stand and trot tests and the
     physics benchmark. -->
<mujoco model="laikago_flat">
  <include file="laikago.xml"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.78" rgb2="0.7 0.7 0.66"
             width="256" height="256"/>
    <material name="ground" texture="grid" texrepeat="8 8" reflectance="0"/>
  </asset>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1" directional="true"/>
    <geom name="ground" type="plane" size="0 0 0.05" material="ground" contype="1" conaffinity="1"
          friction="0.8 0.02 0.01"/>
  </worldbody>
</mujoco>
