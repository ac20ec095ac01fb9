add_executable(comutar main.cpp commands.cpp
  announce_command.cpp demo_command.cpp echo_command.cpp explain_command.cpp plugin_info_command.cpp
  robot_command.cpp fleet_command.cpp robots_command.cpp supervise.cpp sim_command.cpp validate_command.cpp dispatcher_command.cpp task_command.cpp
  security_command.cpp)
target_link_libraries(comutar PRIVATE comutar_simhost CLI11::CLI11)
set_target_properties(comutar PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
target_compile_definitions(comutar PRIVATE COMUTAR_PLUGIN_DIR_FROM_BIN="../${COMUTAR_INSTALL_PLUGIN_DIR}")
comutar_set_warnings(comutar)
