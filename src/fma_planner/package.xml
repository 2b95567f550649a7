<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>fma_planner</name>
  <version>0.1.0</version>
  <description>Planning and control of fma: tracking controller, mission runner, motion primitives (P1), interception MPC (P2).</description>
  <maintainer email="fma@example.org">fma maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>fma_msgs_py</exec_depend>
  <!-- experiments/ only (the in-process arena, campaigns, the flight parts they fly with);
       the flight software itself imports fma_msgs_py alone (tests/unit/test_package_layers.py) -->
  <exec_depend>fma_sim</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
