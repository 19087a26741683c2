<!-- mcrsim as in the paper's Fig. 1: the simulator node, a DualShock 4 through joy_node, and RViz.
     ROS_PACKAGE_PATH=$PWD/build/ros roslaunch mcrsim mcrsim.launch [scene:=...] [rate:=30] [joy:=true] [rviz:=false] -->
<launch>
  <arg name="scene" default="$(find mcrsim)/scenes/planar_calibration.yaml" doc="scene file (YAML)"/>
  <arg name="rate" default="30" doc="publishing rate, Hz"/>
  <arg name="out" default="$(env PWD)/out/ros" doc="recording folder (tip.csv, inputs_applied.csv, ...)"/>
  <arg name="mapping" default="$(find mcrsim)/launch/dualshock4.yaml" doc="gamepad mapping (ROS parameters)"/>
  <arg name="joy" default="false" doc="start joy_node (where the ROS joy package is installed)"/>
  <arg name="joy_dev" default="/dev/input/js0" doc="the gamepad's joystick device"/>
  <arg name="rviz" default="true" doc="start RViz with the shipped view"/>

  <node pkg="mcrsim" type="mcrsim" name="mcrsim" required="true" output="screen"
        args="ros $(arg scene) --rate $(arg rate) --out $(arg out)">
    <rosparam command="load" file="$(arg mapping)"/>
  </node>

  <node if="$(arg joy)" pkg="joy" type="joy_node" name="joy_node">
    <param name="dev" value="$(arg joy_dev)"/>
    <param name="deadzone" value="0.05"/>
    <param name="autorepeat_rate" value="0"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find mcrsim)/rviz/mcrsim.rviz"/>
</launch>
