# libFuzzer harnesses (COMUTAR_FUZZ=ON, clang): cmake/dev.sh test runs each for a bounded time with
# test/fuzz/run.sh; docs/security.md says how to run them long.
# Fast CDR's headers do not compile with clang in C++20 (an ambiguous comparison), so the
# generated types are compiled as C++17, which fastddsgen's code is.
set_target_properties(comutar_information_msgs comutar_msgs comutar_ros2_msgs PROPERTIES CXX_STANDARD 17)

function(comutar_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${name}.cpp ${F_SOURCES})
  target_link_libraries(${name} PRIVATE ${F_LIBRARIES})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  comutar_set_warnings(${name})
endfunction()

set(core ${PROJECT_SOURCE_DIR}/core/src)
comutar_fuzzer(fuzz_query LIBRARIES comutar_module_model nlohmann_json::nlohmann_json spdlog::spdlog)
comutar_fuzzer(fuzz_world LIBRARIES comutar_sim)
comutar_fuzzer(fuzz_manifest LIBRARIES comutar_module_manifest comutar_module_plugin comutar_module_model comutar_sim
  nlohmann_json::nlohmann_json spdlog::spdlog ${CMAKE_DL_LIBS})
comutar_fuzzer(fuzz_messages
  SOURCES ${core}/dds/auction_codec.cpp ${core}/dds/framework_codec.cpp ${core}/dds/task_codec.cpp
          ${core}/dds/recipient_filter.cpp ${core}/dds/wire_limits.cpp ${core}/dataplane/auction_messages.cpp
          ${core}/dds/type_bindings.cpp ${core}/dds/ros2_bindings.cpp
  LIBRARIES comutar_module_model comutar_msgs comutar_ros2_msgs fastrtps fastcdr nlohmann_json::nlohmann_json
            spdlog::spdlog)
target_include_directories(fuzz_messages PRIVATE ${core})
add_custom_target(comutar_fuzzers DEPENDS fuzz_query fuzz_world fuzz_manifest fuzz_messages)
