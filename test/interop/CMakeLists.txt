# Interoperability with another vendor: a Cyclone DDS peer built from comutar's IDL.
enable_language(C)
find_package(CycloneDDS REQUIRED)
find_program(INTEROP_PYTHON3 python3 REQUIRED)

# Rewrite the IDL with ROS 2 names (what rosidl does) at configure time; re-run when it changes.
set(ros2_idl_dir "${CMAKE_CURRENT_BINARY_DIR}/ros2_idl")
set(idl_sources "${PROJECT_SOURCE_DIR}/idl/RobotPose.idl" "${PROJECT_SOURCE_DIR}/idl/Dispatch.idl")
execute_process(
  COMMAND ${INTEROP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/ros2_idl.py ${ros2_idl_dir} ${idl_sources}
  RESULT_VARIABLE ros2_idl_result)
if(NOT ros2_idl_result EQUAL 0)
  message(FATAL_ERROR "ros2_idl.py failed")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${idl_sources} ${CMAKE_CURRENT_SOURCE_DIR}/ros2_idl.py)

idlc_generate(TARGET comutar_cyclone_types FILES "${ros2_idl_dir}/RobotPose.idl" "${ros2_idl_dir}/Dispatch.idl"
  "${CMAKE_CURRENT_SOURCE_DIR}/rosgraph_clock.idl" DEFAULT_EXTENSIBILITY final)
add_executable(cyclone_peer cyclone_peer.c)
target_link_libraries(cyclone_peer PRIVATE comutar_cyclone_types CycloneDDS::ddsc)

comutar_add_test(interop_tests LABEL interop SOURCES interop_test.cpp)
add_dependencies(interop_tests cyclone_peer)
target_compile_definitions(interop_tests PRIVATE CYCLONE_PEER="$<TARGET_FILE:cyclone_peer>")
