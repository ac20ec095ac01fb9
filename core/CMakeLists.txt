# comutar_core: the SDK (include/comutar) and the runtime. A shared library, so that the host
# and every plugin share one copy of its symbols.
add_library(comutar_core SHARED
  src/action.cpp
  src/catalog.cpp
  src/connection_qos.cpp
  src/dds/dds_data_plane.cpp
  src/dds/type_bindings.cpp
  src/dds/recipient_filter.cpp
  src/describe.cpp
  src/embedded_runtime.cpp
  src/feasibility/position_feasibility.cpp
  src/information_type.cpp
  src/manifest.cpp
  src/plugin_loader.cpp
  src/query.cpp
  src/query_service.cpp
  src/resource.cpp
  src/resource_ledger.cpp
  src/result.cpp
  src/robot.cpp
  src/auction.cpp
  src/dds_market.cpp
  src/demand_exchange.cpp
  src/robot_node.cpp
  src/sensor_database.cpp
  src/task_supervisor.cpp)
add_library(comutar::core ALIAS comutar_core)
target_include_directories(comutar_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(comutar_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Fast DDS and the generated types stay private: plugins and apps never see them.
target_link_libraries(comutar_core PRIVATE comutar_msgs fastrtps fastcdr fcl nlohmann_json::nlohmann_json spdlog::spdlog
  ${CMAKE_DL_LIBS})
set_target_properties(comutar_core PROPERTIES
  OUTPUT_NAME comutar_core
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME core)
comutar_set_warnings(comutar_core)

# The host API (loader, manifests, robots, runtimes) for comutar's own apps and tests; not part
# of the plugin SDK.
add_library(comutar_host INTERFACE)
target_include_directories(comutar_host INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(comutar_host INTERFACE comutar_core nlohmann_json::nlohmann_json spdlog::spdlog)
