<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>lff_learner</name>
  <version>0.1.0</version>
  <description>Learning from failed demonstrations: weighted GMM, GMR, the Donut Mixture Model
    (a ROS-free library), the learner node that serves velocities at control rate, and the
    trial manager that runs learning sessions.</description>
  <maintainer email="maintainers@lff-robotics.org">LfF maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>lff_msgs</exec_depend>
  <exec_depend>lff_common</exec_depend>
  <!-- in-process sessions run its Simulation; the demo asks its task registry for the robot -->
  <exec_depend>lff_sim_bridge</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- torch (PETS) comes from PyPI: requirements/tools.in -->
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
