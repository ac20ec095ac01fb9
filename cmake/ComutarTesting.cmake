# Test helpers. Tests are labelled: unit, integration, plugin, interop; slow experiments get
# the label "slow" and are excluded from the default run (ctest -LE slow).

# comutar_add_test(<name> SOURCES <files...> LABELS <labels...> [LIBRARIES <libs...>])
function(comutar_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LABELS;LIBRARIES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE comutar_test_support GTest::gtest_main ${T_LIBRARIES})
  comutar_set_warnings(${name})
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    PROPERTIES LABELS "${T_LABELS}" TIMEOUT 120)
endfunction()

# comutar_add_plugin_test(<plugin>): plugins/<plugin>/<plugin>_test.cpp against the built .so.
function(comutar_add_plugin_test plugin)
  comutar_add_test(${plugin}_test SOURCES ${plugin}_test.cpp LABELS "plugin")
  target_compile_definitions(${plugin}_test PRIVATE COMUTAR_PLUGIN_FILE="$<TARGET_FILE:comutar_${plugin}>")
  add_dependencies(${plugin}_test comutar_${plugin})
endfunction()
