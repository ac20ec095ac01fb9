<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- comutar's DDS messages as a ROS 2 interface package: put this folder (installed as
     share/comutar/ros2/comutar) in a colcon workspace's src/ and `colcon build`, and ROS 2 tools
     decode comutar's topics (`ros2 topic echo /comutar/robots`). The package is named `comutar`,
     not `comutar_msgs`: rosidl puts a package's name on the wire as the types' module, and
     comutar's types are comutar::msg::dds_::* (docs/ros2.md). -->
<package format="3">
  <name>comutar</name>
  <version>0.1.0</version>
  <description>Message definitions of the comutar multi-robot task allocation framework: presence, queries, the auction, demands, the task service, and the sensor-database types</description>
  <maintainer email="comutar@example.org">comutar developers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>builtin_interfaces</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
