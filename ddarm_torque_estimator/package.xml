<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ddarm_torque_estimator</name>
  <version>0.1.0</version>
  <description>Joint torque estimator from measured motor phase currents, and its calibration tool.</description>
  <maintainer email="ddarm@example.com">ddarm developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ddarm_description</exec_depend>
  <!-- calibration_run and sim_acceptance run the simulator core; the bags use ddarm_tools.bag -->
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
