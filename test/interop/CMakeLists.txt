# Interoperability with another vendor: a Cyclone DDS peer built with Cyclone's idlc from the IDL
# comutar installs (share/comutar/idl, its wire form: idl/CMakeLists.txt), unchanged.
enable_language(C)
find_package(CycloneDDS REQUIRED)
find_program(IDLC_EXECUTABLE idlc REQUIRED)  # Debian: cyclonedds-tools

set(cyclone_dir "${CMAKE_CURRENT_BINARY_DIR}/cyclone")
set(cyclone_sources)
foreach(f IN LISTS COMUTAR_WIRE_IDL_FILES)
  get_filename_component(dir "${f}" DIRECTORY)
  get_filename_component(base "${f}" NAME_WE)
  set(out "${cyclone_dir}/${dir}")
  add_custom_command(
    OUTPUT "${out}/${base}.c" "${out}/${base}.h"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${out}"
    COMMAND ${IDLC_EXECUTABLE} -x final -I "${COMUTAR_WIRE_IDL_DIR}" -o "${out}" "${COMUTAR_WIRE_IDL_DIR}/${f}"
    DEPENDS comutar_wire_idl "${COMUTAR_WIRE_IDL_DIR}/${f}"
    COMMENT "idlc: ${f} as installed"
    VERBATIM)
  list(APPEND cyclone_sources "${out}/${base}.c")
endforeach()
# ros_discovery_info in ROS 2 Humble's layout (24-byte Gids), for the Humble reader of ros2_base.
add_custom_command(
  OUTPUT "${cyclone_dir}/humble/ParticipantEntitiesInfoHumble.c" "${cyclone_dir}/humble/ParticipantEntitiesInfoHumble.h"
  COMMAND ${CMAKE_COMMAND} -E make_directory "${cyclone_dir}/humble"
  COMMAND ${IDLC_EXECUTABLE} -x final -o "${cyclone_dir}/humble" "${CMAKE_CURRENT_SOURCE_DIR}/ParticipantEntitiesInfoHumble.idl"
  DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/ParticipantEntitiesInfoHumble.idl"
  COMMENT "idlc: ros_discovery_info in Humble's layout"
  VERBATIM)
list(APPEND cyclone_sources "${cyclone_dir}/humble/ParticipantEntitiesInfoHumble.c")
add_library(comutar_cyclone_types STATIC ${cyclone_sources})
target_include_directories(comutar_cyclone_types PUBLIC "${cyclone_dir}")
target_link_libraries(comutar_cyclone_types PUBLIC CycloneDDS::ddsc)

add_executable(cyclone_peer cyclone_peer.c)
target_link_libraries(cyclone_peer PRIVATE comutar_cyclone_types CycloneDDS::ddsc)

comutar_add_test(interop_tests LABEL interop SOURCES interop_test.cpp)
add_dependencies(interop_tests cyclone_peer)
target_compile_definitions(interop_tests PRIVATE CYCLONE_PEER="$<TARGET_FILE:cyclone_peer>")

# A ROS 2 base on the wire (Odometry, LaserScan, Twist; a sim-server's topics read as ROS 2 reads them).
add_executable(ros2_base ros2_base.c)
target_link_libraries(ros2_base PRIVATE comutar_cyclone_types CycloneDDS::ddsc m)
foreach(row "drive;90" "blind;91")
  list(GET row 0 case)
  list(GET row 1 domain)
  add_test(NAME ros2_base_${case}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros2_robot.sh $<TARGET_FILE:comutar> $<TARGET_FILE:ros2_base>
            $<TARGET_FILE:cyclone_peer> ${PROJECT_SOURCE_DIR}/scenarios/transport_survey/r1.json ${domain} ${case})
  set_tests_properties(ros2_base_${case} PROPERTIES LABELS "interop;dds" TIMEOUT 90)
endforeach()
add_test(NAME ros2_sim_server_topics
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros2_sim.sh $<TARGET_FILE:comutar> $<TARGET_FILE:ros2_base>
          ${PROJECT_SOURCE_DIR}/scenarios/box_push 92)
set_tests_properties(ros2_sim_server_topics PROPERTIES LABELS "interop;dds" TIMEOUT 60)
# Each robot of a fleet is a ROS 2 node of its own on the one participant.
add_test(NAME ros2_fleet_nodes
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros2_fleet_nodes.sh $<TARGET_FILE:comutar> $<TARGET_FILE:ros2_base>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey ${PROJECT_SOURCE_DIR}/scenarios/box_push 68)
set_tests_properties(ros2_fleet_nodes PROPERTIES LABELS "interop;dds" TIMEOUT 60)
# The ROS 2 package's .msg files describe the wire exactly (the IDL's structs, fields, layouts).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME ros2_msgs_match_idl
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/msg_matches_idl.py ${PROJECT_SOURCE_DIR}/idl/comutar/msg
          ${PROJECT_SOURCE_DIR}/packaging/ros2/comutar)
set_tests_properties(ros2_msgs_match_idl PROPERTIES LABELS "interop")
add_test(NAME ros2_names_refused
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros2_names.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey/r1.json 93)
set_tests_properties(ros2_names_refused PROPERTIES LABELS "interop")
add_test(NAME ros2_base_failover
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros2_failover.sh $<TARGET_FILE:comutar> $<TARGET_FILE:ros2_base>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 96)
set_tests_properties(ros2_base_failover PROPERTIES LABELS "interop;dds" TIMEOUT 90)
add_test(NAME log_flood_bounded
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/log_flood.sh $<TARGET_FILE:comutar> $<TARGET_FILE:cyclone_peer>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey/r1.json 97)
set_tests_properties(log_flood_bounded PROPERTIES LABELS "interop;dds" TIMEOUT 90)
# Samples of 10^6 members from a hostile peer are refused unread; the robot's memory stays (about 10 s).
add_test(NAME oversize_refused
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/oversize_refused.sh $<TARGET_FILE:comutar> $<TARGET_FILE:cyclone_peer>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey/r1.json 89)
set_tests_properties(oversize_refused PROPERTIES LABELS "interop;dds" TIMEOUT 90)
