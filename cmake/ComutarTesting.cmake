# Test helpers. Tests are labelled: unit, integration, plugin, interop; slow experiments get
# the label "slow" and are excluded from the default run (ctest -LE slow).

# comutar_add_test(<name> SOURCES <files...> LABEL <label> [LIBRARIES <libs...>])
# One label per test binary: discovered tests get their properties as a flat list, so a second
# label would be read as a property name.
function(comutar_add_test name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE comutar_test_support GTest::gtest_main ${T_LIBRARIES})
  comutar_set_warnings(${name})
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    PROPERTIES LABELS ${T_LABEL} TIMEOUT 120)
endfunction()

# comutar_add_plugin_test(<plugin>): plugins/<plugin>/<plugin>_test.cpp against the built .so.
function(comutar_add_plugin_test plugin)
  cmake_parse_arguments(ARG "" "" "LIBRARIES" ${ARGN})
  comutar_add_test(${plugin}_test SOURCES ${plugin}_test.cpp LABEL plugin LIBRARIES ${ARG_LIBRARIES})
  target_compile_definitions(${plugin}_test PRIVATE COMUTAR_PLUGIN_FILE="$<TARGET_FILE:comutar_${plugin}>")
  add_dependencies(${plugin}_test comutar_${plugin})
endfunction()
