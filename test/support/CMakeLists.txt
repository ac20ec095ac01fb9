add_library(comutar_test_support INTERFACE)
target_include_directories(comutar_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(comutar_test_support INTERFACE comutar_host GTest::gtest)
target_compile_definitions(comutar_test_support INTERFACE
  COMUTAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  COMUTAR_BINARY_DIR="${PROJECT_BINARY_DIR}"
  COMUTAR_PLUGIN_DIR="${COMUTAR_PLUGIN_OUTPUT_DIRECTORY}"
  COMUTAR_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/test/plugins")
