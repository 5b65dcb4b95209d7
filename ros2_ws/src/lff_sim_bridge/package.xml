<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>lff_sim_bridge</name>
  <version>0.1.0</version>
  <description>MuJoCo simulation of the Barrett WAM, UR5, Baxter and NAO with the FlipUp, Basket
    and NAO-basket task scenes (a ROS-free core), and the sim bridge node.</description>
  <maintainer email="maintainers@lff-robotics.org">LfF maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>lff_msgs</exec_depend>
  <exec_depend>lff_common</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <!-- mujoco comes from PyPI (the `mujoco` wheel); rosdep has no key for it -->
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
