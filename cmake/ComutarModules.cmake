# The core runtime is built from modules: one folder under core/src each, one OBJECT library
# each, all linked into the one shared comutar_core. A module names the modules it may use
# (DEPENDS); the layout test (test/layout/check_layout.py) reads the table this file writes and
# fails when a module includes a header of a module it may not use, so the allowed directions
# are code, not a comment.
#
# comutar_module(<name> SOURCES <files...> [DEPENDS <modules...>] [LIBRARIES <libs...>])
#   <name>       the folder core/src/<name>; headers are included as "<name>/<file>.hpp"
#   DEPENDS      modules whose headers <name> includes (their own DEPENDS come with them)
#   LIBRARIES    third-party libraries only this module may use (FCL, Fast DDS, ...)
set(COMUTAR_CORE_SRC_DIR "${PROJECT_SOURCE_DIR}/core/src")
set_property(GLOBAL PROPERTY COMUTAR_MODULES "")

function(comutar_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPENDS;LIBRARIES" ${ARGN})
  set(target comutar_module_${name})
  list(TRANSFORM M_SOURCES PREPEND "${COMUTAR_CORE_SRC_DIR}/${name}/")
  add_library(${target} OBJECT ${M_SOURCES})
  target_include_directories(${target} PUBLIC ${COMUTAR_CORE_SRC_DIR} ${PROJECT_SOURCE_DIR}/core/include)
  target_link_libraries(${target} PRIVATE nlohmann_json::nlohmann_json spdlog::spdlog ${M_LIBRARIES})
  foreach(dep IN LISTS M_DEPENDS)
    target_link_libraries(${target} PUBLIC comutar_module_${dep})
  endforeach()
  comutar_set_warnings(${target})
  set_property(GLOBAL APPEND PROPERTY COMUTAR_MODULES ${name})
  set_property(GLOBAL PROPERTY COMUTAR_MODULE_${name}_DEPENDS "${M_DEPENDS}")
endfunction()

# Writes <build>/comutar_modules.txt: "<module>: <dep> <dep> ..." a line each, for the layout test.
function(comutar_write_module_table)
  get_property(modules GLOBAL PROPERTY COMUTAR_MODULES)
  set(text "")
  foreach(m IN LISTS modules)
    get_property(deps GLOBAL PROPERTY COMUTAR_MODULE_${m}_DEPENDS)
    list(JOIN deps " " deps)
    string(APPEND text "${m}: ${deps}\n")
  endforeach()
  file(WRITE "${PROJECT_BINARY_DIR}/comutar_modules.txt" "${text}")
endfunction()
