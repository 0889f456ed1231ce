<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ddarm_tools</name>
  <version>0.1.0</version>
  <description>MCAP recorder, bag analysis, design analysis and experiments for the MIT direct-drive arm.</description>
  <maintainer email="ddarm@example.com">ddarm developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ddarm_description</exec_depend>
  <exec_depend>ddarm_sim</exec_depend>
  <exec_depend>ddarm_control</exec_depend>
  <exec_depend>ddarm_torque_estimator</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
