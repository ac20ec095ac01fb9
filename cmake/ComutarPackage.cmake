# Install rules, the CMake package and the pkg-config file (so that plugin authors build against
# comutar from outside this tree: find_package(comutar) + comutar_add_plugin(...), or
# `pkg-config comutar`), and a CPack configuration that builds a Debian package installing
# under /usr. Shipped plugins install themselves (comutar_add_plugin(... INSTALL)).
include(CMakePackageConfigHelpers)

install(TARGETS comutar_core EXPORT comutarTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY core/include/comutar DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS comutar RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# What a user of the installed tree needs besides the binaries: the wire types as IDL in their
# wire form (for any vendor's DDS program, idl/CMakeLists.txt), the comutar_msgs ROS 2 package, the
# manifests' JSON Schemas, the scenarios as examples, the docs, the licence.
set(COMUTAR_INSTALL_DATA_DIR ${CMAKE_INSTALL_DATADIR}/comutar)
install(DIRECTORY ${COMUTAR_WIRE_IDL_DIR}/ DESTINATION ${COMUTAR_INSTALL_DATA_DIR}/idl FILES_MATCHING PATTERN "*.idl")
install(DIRECTORY packaging/ros2/comutar DESTINATION ${COMUTAR_INSTALL_DATA_DIR}/ros2)
install(DIRECTORY docs/schemas/ DESTINATION ${COMUTAR_INSTALL_DATA_DIR}/schemas)
install(DIRECTORY web/ DESTINATION ${COMUTAR_INSTALL_DATA_DIR}/web)
install(DIRECTORY scenarios/ DESTINATION ${COMUTAR_INSTALL_DATA_DIR}/examples/scenarios)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} PATTERN schemas EXCLUDE)
install(FILES README.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})

set(COMUTAR_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/comutar)
install(EXPORT comutarTargets NAMESPACE comutar:: DESTINATION ${COMUTAR_CMAKE_DIR})
configure_package_config_file(cmake/comutarConfig.cmake.in
  ${CMAKE_BINARY_DIR}/comutarConfig.cmake INSTALL_DESTINATION ${COMUTAR_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/comutarConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/comutarConfig.cmake ${CMAKE_BINARY_DIR}/comutarConfigVersion.cmake
  cmake/ComutarPlugin.cmake DESTINATION ${COMUTAR_CMAKE_DIR})

# pkg-config: the SDK's headers and library, and where plugins go (`pkg-config --variable=plugindir`).
# Relocatable: the prefix is found from the .pc file's own folder, so the same file serves a
# `cmake --install --prefix P` and the .deb under /usr.
file(RELATIVE_PATH COMUTAR_PC_TO_PREFIX "/root/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/root")
file(STRINGS core/include/comutar/plugin.hpp abi_line REGEX "^#define COMUTAR_PLUGIN_ABI_VERSION [0-9]+")
string(REGEX REPLACE ".* ([0-9]+)$" "\\1" COMUTAR_ABI_FOR_PC "${abi_line}")
string(REGEX REPLACE "/$" "" COMUTAR_PC_TO_PREFIX "${COMUTAR_PC_TO_PREFIX}")
configure_file(cmake/comutar.pc.in ${CMAKE_BINARY_DIR}/comutar.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/comutar.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# `cpack -G DEB` in the build folder: comutar_<version>_<arch>.deb, installing under /usr, its
# dependencies computed from the binaries (dpkg-shlibdeps), stripped.
set(CPACK_PACKAGE_NAME comutar)
set(CPACK_PACKAGE_VENDOR "the comutar authors")
set(CPACK_PACKAGE_CONTACT "comutar maintainers <comutar@example.org>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# Found by dpkg-shlibdeps in the build tree, where the plugins' RUNPATH does not reach it yet.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS ${CMAKE_BINARY_DIR}/core)
# Not a library dependency, but the figures need it; fastdds-tools gives the Discovery Server.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "gnuplot-nox, fastdds-tools")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
  "CoMutaR: multi-robot task allocation and coordination on DDS\n Action plugins over share-restricted resources, a single-round auction that forms\n coalitions across robots, sensor databases as DDS topics, and a kinematic simulator.")
include(CPack)
