<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>lff_common</name>
  <version>0.1.0</version>
  <description>What every lff package shares: the bag store (rosbag2 directories with MCAP
    storage: reader, recorder, labels, bag info), one vocabulary of input checks, declared
    parameter tables, interface names and QoS, the process launcher, and (in lff_common.ros)
    the rclpy helpers every node uses.</description>
  <maintainer email="maintainers@lff-robotics.org">LfF maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>lff_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>action_msgs</exec_depend>
  <exec_depend>unique_identifier_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- rosbags, mcap and mcap-ros2-support come from PyPI -->
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
