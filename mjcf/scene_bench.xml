<!-- The gripper over a rigid floor, for MuJoCo-only tests (the sand bed comes from the DEM).
     The floor's slope is set at load time (sinkenv.model.bench_model); world z is vertical. -->
<mujoco model="scar_e_gripper bench (rigid floor)">
  <include file="gripper.xml"/>

  <option timestep="0.0005" integrator="implicitfast" gravity="0 0 -9.81" cone="elliptic"/>

  <statistic center="0 0 0.03" extent="0.35"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global azimuth="130" elevation="-25" offwidth="1280" offheight="960"/>
    <quality shadowsize="4096"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="3072"/>
    <texture type="2d" name="groundplane" builtin="checker" rgb1="0.76 0.70 0.55"
             rgb2="0.70 0.64 0.50" width="256" height="256"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="10 10" reflectance="0.02"/>
  </asset>

  <worldbody>
    <light pos="0.3 -0.3 1.0" dir="-0.3 0.3 -1" directional="true"/>
    <!-- contype 1 / conaffinity 2: touched by the gripper's collision geoms only -->
    <geom name="floor" type="plane" size="0.4 0.4 0.01" material="groundplane"
          contype="1" conaffinity="2" friction="0.65 0.005 0.0001"/>
    <camera name="side" pos="0.26 -0.26 0.17" xyaxes="1 1 0 -0.35 0.35 1" fovy="45"/>
  </worldbody>
</mujoco>
