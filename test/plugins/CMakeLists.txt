# Test plugins: real .so files, good and deliberately broken, built into one folder.
set(out "${PROJECT_BINARY_DIR}/test/plugins")
comutar_add_plugin(test_demands SOURCES test_demands.cpp OUTPUT_DIRECTORY ${out})
comutar_add_plugin(test_custom_kind SOURCES test_custom_kind.cpp OUTPUT_DIRECTORY ${out})
comutar_add_plugin(test_throws_in_registration SOURCES test_throws_in_registration.cpp OUTPUT_DIRECTORY ${out})
comutar_add_plugin(test_duplicate_action SOURCES test_duplicate_action.cpp OUTPUT_DIRECTORY ${out})
comutar_add_plugin(test_duplicate_within SOURCES test_duplicate_within.cpp OUTPUT_DIRECTORY ${out})
comutar_add_plugin(test_abi_mismatch SOURCES test_abi_mismatch.cpp OUTPUT_DIRECTORY ${out})
target_compile_definitions(test_abi_mismatch PRIVATE COMUTAR_PLUGIN_ABI_VERSION=999)
# A shared library without the entry point, as if COMUTAR_PLUGIN were forgotten.
add_library(test_no_entry MODULE test_no_entry.cpp)
set_target_properties(test_no_entry PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${out} PREFIX "lib")
comutar_set_warnings(test_no_entry)
add_custom_target(comutar_test_plugins DEPENDS test_demands test_custom_kind test_throws_in_registration
  test_duplicate_action test_duplicate_within test_abi_mismatch test_no_entry)
