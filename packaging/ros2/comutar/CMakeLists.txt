# comutar's messages for a ROS 2 workspace (package.xml says why the package is named `comutar`).
cmake_minimum_required(VERSION 3.8)
project(comutar)
find_package(ament_cmake REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(rosidl_default_generators REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/ActionInfo.msg"
  "msg/ActionStateInfo.msg"
  "msg/AnnouncedTask.msg"
  "msg/Announcement.msg"
  "msg/Award.msg"
  "msg/BidReply.msg"
  "msg/BoxPose.msg"
  "msg/Circle.msg"
  "msg/DemandMessage.msg"
  "msg/DemandValue.msg"
  "msg/DispatcherBeat.msg"
  "msg/InputLink.msg"
  "msg/MotionState.msg"
  "msg/MotionWindow.msg"
  "msg/Obstacles.msg"
  "msg/OfferRelease.msg"
  "msg/OfferReply.msg"
  "msg/ParamInfo.msg"
  "msg/ProducerRequest.msg"
  "msg/ProgressAck.msg"
  "msg/ProgressReport.msg"
  "msg/QueryAnswer.msg"
  "msg/QueryRequest.msg"
  "msg/RangeData.msg"
  "msg/ResourceInfo.msg"
  "msg/ResourceState.msg"
  "msg/RobotAnnouncement.msg"
  "msg/RobotPose.msg"
  "msg/RobotState.msg"
  "msg/StartReport.msg"
  "msg/TaskAnswer.msg"
  "msg/TaskAward.msg"
  "msg/TaskReply.msg"
  "msg/TaskRequest.msg"
  "msg/TaskStart.msg"
  "msg/TaskStatus.msg"
  "msg/TaskStep.msg"
  "msg/VelocityCommand.msg"
  "msg/Withdrawal.msg"
  DEPENDENCIES builtin_interfaces)
ament_export_dependencies(rosidl_default_runtime)
ament_package()
