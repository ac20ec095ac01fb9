# comutar_core: the SDK (include/comutar) and the runtime, built from one module per folder of
# src/ (cmake/ComutarModules.cmake). A shared library, so that the host and every plugin share
# one copy of its symbols. docs/architecture.md draws the modules and their directions.
include(ComutarModules)

# The SDK's implementation, the resource algebra and the per-robot ledger.
comutar_module(model SOURCES
  action.cpp information_type.cpp query.cpp resource.cpp result.cpp resource_ledger.cpp version.cpp names.cpp
  response_time.cpp input_file.cpp)
set_source_files_properties(src/model/version.cpp PROPERTIES
  COMPILE_DEFINITIONS "COMUTAR_VERSION_STRING=\"${PROJECT_VERSION}\"")
# Action types from plugins: the catalog, the loader, and what a plugin declares, printed.
comutar_module(plugin SOURCES catalog.cpp plugin_loader.cpp describe.cpp
  DEPENDS model LIBRARIES ${CMAKE_DL_LIBS})
# Robot and scenario manifests, parsed into plain structs and validated.
comutar_module(manifest SOURCES manifest.cpp DEPENDS plugin)
# Position feasibility (the only module that uses FCL).
comutar_module(feasibility SOURCES position_feasibility.cpp DEPENDS model LIBRARIES fcl)
# One composed robot: admission (Eq. 5), chains, motion control, failures.
comutar_module(robot SOURCES robot.cpp robot_admission.cpp robot_motion.cpp plugin_watch.cpp DEPENDS manifest feasibility)
# DDS Security's identities: a CA, certificates, signed governance and permissions, roles (the only
# module that uses OpenSSL directly).
comutar_module(security SOURCES roles.cpp pki.cpp revocation.cpp identity.cpp openssl_util.cpp DEPENDS model LIBRARIES OpenSSL::Crypto)
# Sensor databases, queries and their QoS, and the interface to DDS (no Fast DDS here).
comutar_module(dataplane SOURCES auction_messages.cpp connection_qos.cpp transport.cpp sensor_database.cpp query_service.cpp
  provenance.cpp
  DEPENDS model)
# The auction (Algorithm 1) and the task supervisor (re-forming, give-up, come and go).
comutar_module(allocation SOURCES auction.cpp in_process_market.cpp auctioneer.cpp task_supervisor.cpp task_check.cpp
  DEPENDS robot)
# A whole scenario in one process.
comutar_module(embedded SOURCES embedded_runtime.cpp DEPENDS allocation)
# One robot per process: the auction, demands and presence over the data plane.
comutar_module(distributed SOURCES dds_market.cpp dds_market_auctioneer.cpp dds_market_robot.cpp demand_exchange.cpp
  robot_node.cpp DEPENDS allocation dataplane)
# The data plane on Fast DDS (the only module that uses Fast DDS and the generated types).
comutar_module(dds SOURCES dds_data_plane.cpp dds_endpoints.cpp hosted_plane.cpp participant_qos.cpp auction_codec.cpp framework_codec.cpp type_bindings.cpp recipient_filter.cpp
  task_codec.cpp task_topics.cpp clock_topic.cpp shm_cleaner.cpp ros2_bindings.cpp ros_discovery.cpp message_guard.cpp
  presence_book.cpp secure_participant.cpp wire_limits.cpp robot_state_topic.cpp discovery_serializer.cpp
  DEPENDS dataplane security LIBRARIES comutar_msgs comutar_ros2_msgs fastrtps fastcdr)

# A robot's body behind its standard ROS 2 topics (odom, scan, cmd_vel, map): docs/ros2.md.
comutar_module(ros2 SOURCES ros2_topics.cpp ros2_devices.cpp occupancy.cpp DEPENDS dataplane feasibility)

# The task service: the dispatcher, its SQLite store and HTTP API (the only module that uses SQLite
# and cpp-httplib).
comutar_module(dispatch SOURCES task_store.cpp task_validation.cpp dispatcher.cpp dispatcher_roles.cpp task_client.cpp task_json.cpp task_table.cpp http_api.cpp
  fleet_view.cpp dashboard.cpp
  DEPENDS distributed LIBRARIES SQLite::SQLite3 PkgConfig::HTTPLIB)
# The dashboard's page is served from the source tree in a build tree, from share/comutar/web once installed.
set_source_files_properties(src/dispatch/dashboard.cpp PROPERTIES
  COMPILE_DEFINITIONS "COMUTAR_SOURCE_WEB_DIR=\"${PROJECT_SOURCE_DIR}/web\"")

set(COMUTAR_CORE_MODULES model plugin manifest feasibility robot security dataplane allocation embedded distributed dds dispatch ros2)
add_library(comutar_core SHARED)
add_library(comutar::core ALIAS comutar_core)
foreach(m IN LISTS COMUTAR_CORE_MODULES)
  target_link_libraries(comutar_core PRIVATE comutar_module_${m})
endforeach()
target_include_directories(comutar_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Fast DDS and the generated types stay private: plugins and apps never see them.
target_link_libraries(comutar_core PRIVATE comutar_msgs comutar_ros2_msgs fastrtps fastcdr fcl SQLite::SQLite3 PkgConfig::HTTPLIB OpenSSL::Crypto
  nlohmann_json::nlohmann_json
  spdlog::spdlog ${CMAKE_DL_LIBS})
set_target_properties(comutar_core PROPERTIES
  OUTPUT_NAME comutar_core
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME core)
comutar_set_warnings(comutar_core)

# The host API (loader, manifests, robots, runtimes) for comutar's own apps and tests; not part
# of the plugin SDK. Headers are included with their module's prefix ("robot/robot.hpp").
add_library(comutar_host INTERFACE)
target_include_directories(comutar_host INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(comutar_host INTERFACE comutar_core nlohmann_json::nlohmann_json spdlog::spdlog)

# The simulator host: the simulator's DDS process (sim-server), the embedded run, the robot
# processes of a one-command distributed run, run records and figures. Its own library: the
# core knows nothing of the simulator.
comutar_module(simhost SOURCES dispatcher_process.cpp fleet.cpp robot_processes.cpp robot_script.cpp ros2_body.cpp run_record.cpp sim_clock.cpp
  sim_run.cpp sim_server.cpp spawn.cpp world_map.cpp
  DEPENDS embedded dispatch ros2 security LIBRARIES comutar_sim)
add_library(comutar_simhost STATIC)
target_link_libraries(comutar_simhost PUBLIC comutar_module_simhost comutar_host comutar_sim)
comutar_write_module_table()
