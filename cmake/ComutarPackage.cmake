# Install rules and the CMake package, so that plugin authors can build against comutar from
# outside this tree:  find_package(comutar) + comutar_add_plugin(...).
include(CMakePackageConfigHelpers)

install(TARGETS comutar_core EXPORT comutarTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY core/include/comutar DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS comutar RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS comutar_read_laser comutar_localize comutar_detect_obstacle comutar_avoid_obstacle comutar_relay_data
  LIBRARY DESTINATION ${COMUTAR_INSTALL_PLUGIN_DIR})

set(COMUTAR_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/comutar)
install(EXPORT comutarTargets NAMESPACE comutar:: DESTINATION ${COMUTAR_CMAKE_DIR})
configure_package_config_file(cmake/comutarConfig.cmake.in
  ${CMAKE_BINARY_DIR}/comutarConfig.cmake INSTALL_DESTINATION ${COMUTAR_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/comutarConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/comutarConfig.cmake ${CMAKE_BINARY_DIR}/comutarConfigVersion.cmake
  cmake/ComutarPlugin.cmake DESTINATION ${COMUTAR_CMAKE_DIR})
# Shipped plugins find the core two levels up (<libdir>/comutar/plugins -> <libdir>).
set_target_properties(comutar_read_laser comutar_localize comutar_detect_obstacle comutar_avoid_obstacle
  comutar_relay_data PROPERTIES INSTALL_RPATH "$ORIGIN/../..")
