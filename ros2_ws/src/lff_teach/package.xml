<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>lff_teach</name>
  <version>0.1.0</version>
  <description>Demonstrations: kinesthetic and skeleton recording into MCAP rosbag2 bags,
    skeleton-to-NAO mapping and refinement (a ROS-free core), the teach node, scripted
    demonstrators and a bag player.</description>
  <maintainer email="maintainers@lff-robotics.org">LfF maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>lff_msgs</exec_depend>
  <exec_depend>lff_common</exec_depend>
  <!-- the demonstrators and the replay use the task API and the Simulation -->
  <exec_depend>lff_sim_bridge</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <!-- rosbags, mcap and mcap-ros2-support come from PyPI -->
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
