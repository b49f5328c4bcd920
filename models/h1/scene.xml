<!-- The H1 on a floor plane, for MuJoCo. Time step and substeps are set from config at load time. -->
<mujoco model="h1_19dof_scene">
  <include file="h1_19dof.xml"/>
  <option timestep="0.005" integrator="implicitfast" cone="pyramidal" iterations="10" ls_iterations="10">
    <flag eulerdamp="disable"/>
  </option>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="135" elevation="-20"/>
  </visual>
  <asset>
    <texture type="2d" name="grid" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3"
             markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="grid" texture="grid" texuniform="true" texrepeat="5 5" reflectance="0.2"/>
  </asset>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="0" conaffinity="1" friction="1 0.005 0.0001"/>
  </worldbody>
</mujoco>
