# comutar_add_plugin(<name> SOURCES <files...> [LIBRARIES <libs...>] [OUTPUT_DIRECTORY <dir>] [INSTALL])
#
# Builds an action plugin: a MODULE library named lib<name>.so that links the comutar SDK
# (the shared core), hides every symbol but the entry point, and lands in one plugin folder.
# INSTALL: `cmake --install` puts it in <libdir>/comutar/plugins, where the comutar executable
# looks for the plugins shipped beside it.
# This file is used both inside the comutar tree and from the installed/exported package.
function(comutar_add_plugin name)
  cmake_parse_arguments(PLUGIN "INSTALL" "OUTPUT_DIRECTORY" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT PLUGIN_SOURCES)
    message(FATAL_ERROR "comutar_add_plugin(${name}): SOURCES is required")
  endif()
  add_library(${name} MODULE ${PLUGIN_SOURCES})
  if(TARGET comutar::core)
    target_link_libraries(${name} PRIVATE comutar::core ${PLUGIN_LIBRARIES})
  else()
    target_link_libraries(${name} PRIVATE comutar_core ${PLUGIN_LIBRARIES})
  endif()
  set_target_properties(${name} PROPERTIES
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    PREFIX "lib")
  if(PLUGIN_OUTPUT_DIRECTORY)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${PLUGIN_OUTPUT_DIRECTORY}")
  elseif(DEFINED COMUTAR_PLUGIN_OUTPUT_DIRECTORY)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${COMUTAR_PLUGIN_OUTPUT_DIRECTORY}")
  endif()
  if(COMMAND comutar_set_warnings)
    comutar_set_warnings(${name})
  endif()
  if(PLUGIN_INSTALL)
    include(GNUInstallDirs)
    set(dir "${CMAKE_INSTALL_LIBDIR}/comutar/plugins")
    install(TARGETS ${name} LIBRARY DESTINATION "${dir}")
    # The core is two levels up (<libdir>/comutar/plugins -> <libdir>).
    set_target_properties(${name} PROPERTIES INSTALL_RPATH "$ORIGIN/../..")
  endif()
endfunction()
