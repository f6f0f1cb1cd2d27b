<!-- The Unitree G1 of ../shared/robots/unitree_g1 (Menagerie's, unchanged) on its floor, with MuJoCo's
     noslip pass on the elliptic friction cone, as ginga_h runs: MuJoCo's soft contacts let a foot creep
     under any tangential load, inside the friction cone too (the G1's four sole spheres crept 10-21 mm
     in a 15 s samba, the nominal rollout included); the noslip pass removes that creep inside the cone and
     keeps real sliding outside it (docs/method.md s.9). Otherwise Menagerie's scene.xml. -->
<mujoco model="g1_29dof_rev_1_0 scene, noslip">
  <include file="../../../shared/robots/unitree_g1/g1.xml"/>
  <compiler meshdir="../../../shared/robots/unitree_g1/assets"/>
  <option cone="elliptic" noslip_iterations="10"/>

  <statistic center="1 -0.8 1.1" extent=".35"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.1 0.1 0.1" specular="0.9 0.9 0.9"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global azimuth="140" elevation="-20"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="3072"/>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3"
      markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5" reflectance="0.2"/>
  </asset>

  <worldbody>
    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane"/>
  </worldbody>
</mujoco>
