<?xml version="1.0"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.14.0</version>
  <description>tf2_msgs/TFMessage only (the /tf and /tf_static message), built from the same definition as upstream so its type hash matches</description>
  <maintainer email="brainnav@example.com">BrainNav</maintainer>
  <license>BSD</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>geometry_msgs</depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export><build_type>ament_cmake</build_type></export>
</package>
