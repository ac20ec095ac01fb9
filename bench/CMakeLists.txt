# Benchmarks: figures printed by harnesses, never asserted in tests. The baseline in
# data_plane_latency uses Fast DDS directly, on purpose: it is what the data plane is measured against.
# The smoke runs use domains 66, 80, 84-87 and 94 (data_plane_latency also domain + 1), which no test
# uses, so `ctest -L dds` can run them beside the default suite.
add_executable(data_plane_latency data_plane_latency.cpp)
target_link_libraries(data_plane_latency PRIVATE comutar_host comutar_msgs fastrtps fastcdr)
comutar_set_warnings(data_plane_latency)

if(COMUTAR_BUILD_TESTS)
  # A short run so that the harness itself keeps working; label `slow` keeps it out of the default run.
  add_test(NAME bench_data_plane_smoke COMMAND data_plane_latency --samples 200 --rounds 1 --domain 84)
  set_tests_properties(bench_data_plane_smoke PROPERTIES LABELS "slow;bench" TIMEOUT 120)
endif()

find_package(benchmark REQUIRED)
add_executable(feasibility_bench feasibility_bench.cpp)
target_link_libraries(feasibility_bench PRIVATE comutar_host benchmark::benchmark)
comutar_set_warnings(feasibility_bench)
if(COMUTAR_BUILD_TESTS)
  add_test(NAME bench_feasibility_smoke COMMAND feasibility_bench --benchmark_min_time=0.01)
  set_tests_properties(bench_feasibility_smoke PROPERTIES LABELS "slow;bench" TIMEOUT 120)
endif()

add_executable(plugin_watch_bench plugin_watch_bench.cpp)
target_link_libraries(plugin_watch_bench PRIVATE comutar_host benchmark::benchmark)
comutar_set_warnings(plugin_watch_bench)
if(COMUTAR_BUILD_TESTS)
  add_test(NAME bench_plugin_watch_smoke COMMAND plugin_watch_bench --benchmark_min_time=0.01)
  set_tests_properties(bench_plugin_watch_smoke PROPERTIES LABELS "slow;bench" TIMEOUT 120)
endif()

add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE comutar_sim benchmark::benchmark)
comutar_set_warnings(sim_bench)
if(COMUTAR_BUILD_TESTS)
  add_test(NAME bench_sim_smoke COMMAND sim_bench --benchmark_min_time=0.01)
  set_tests_properties(bench_sim_smoke PROPERTIES LABELS "slow;bench" TIMEOUT 300)
endif()

add_executable(auction_bench auction_bench.cpp)
target_link_libraries(auction_bench PRIVATE comutar_host)
target_compile_definitions(auction_bench PRIVATE COMUTAR_PLUGIN_DIR="${COMUTAR_PLUGIN_OUTPUT_DIRECTORY}")
add_dependencies(auction_bench comutar_localize comutar_transport)
comutar_set_warnings(auction_bench)
if(COMUTAR_BUILD_TESTS)
  add_test(NAME bench_auction_smoke COMMAND auction_bench --instances 2 --robots 2,5)
  set_tests_properties(bench_auction_smoke PROPERTIES LABELS "slow;bench" TIMEOUT 120)
endif()

add_executable(auction_dds_bench auction_dds_bench.cpp)
target_link_libraries(auction_dds_bench PRIVATE comutar_host)
target_compile_definitions(auction_dds_bench PRIVATE COMUTAR_PLUGIN_DIR="${COMUTAR_PLUGIN_OUTPUT_DIRECTORY}")
add_dependencies(auction_dds_bench comutar_localize comutar_transport)
comutar_set_warnings(auction_dds_bench)
if(COMUTAR_BUILD_TESTS)
  add_test(NAME bench_auction_dds_smoke COMMAND auction_dds_bench --instances 1 --robots 2,4 --domain 87)
  set_tests_properties(bench_auction_dds_smoke PROPERTIES LABELS "slow;bench;dds" TIMEOUT 180)
endif()

add_executable(dispatcher_bench dispatcher_bench.cpp)
target_link_libraries(dispatcher_bench PRIVATE comutar_host SQLite::SQLite3)
target_compile_definitions(dispatcher_bench PRIVATE COMUTAR_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/test/plugins")
comutar_set_warnings(dispatcher_bench)
if(COMUTAR_BUILD_TESTS)
  add_dependencies(dispatcher_bench comutar_test_plugins)
  add_test(NAME bench_dispatcher_smoke COMMAND dispatcher_bench --tasks 20 --robots 2 --failovers 2 --domain 86 --dir ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(bench_dispatcher_smoke PROPERTIES LABELS "slow;bench;dds" TIMEOUT 180)
endif()

add_executable(ros2_device_latency ros2_device_latency.cpp)
target_link_libraries(ros2_device_latency PRIVATE comutar_host)
target_compile_definitions(ros2_device_latency PRIVATE COMUTAR_PLUGIN_DIR="${COMUTAR_PLUGIN_OUTPUT_DIRECTORY}")
add_dependencies(ros2_device_latency comutar_localize comutar_transport)
comutar_set_warnings(ros2_device_latency)
if(COMUTAR_BUILD_TESTS)
  add_test(NAME bench_ros2_device_smoke COMMAND ros2_device_latency --ticks 50 --rounds 1 --domain 94)
  set_tests_properties(bench_ros2_device_smoke PROPERTIES LABELS "slow;bench;dds" TIMEOUT 120)
endif()

# Discovery at scale: `comutar fleet` processes found by simple discovery and by the Discovery Server.
add_executable(discovery_bench discovery_bench.cpp)
target_link_libraries(discovery_bench PRIVATE comutar_host)
target_compile_definitions(discovery_bench PRIVATE COMUTAR_EXE="$<TARGET_FILE:comutar>")
add_dependencies(discovery_bench comutar comutar_localize comutar_transport)
comutar_set_warnings(discovery_bench)
if(COMUTAR_BUILD_TESTS)
  add_test(NAME bench_discovery_smoke COMMAND discovery_bench --robots 4 --per-process 2 --domain 80 --port 11912)
  set_tests_properties(bench_discovery_smoke PROPERTIES LABELS "slow;bench;dds" TIMEOUT 180)
endif()

# Robots per process in `comutar sim --processes` (bench/robots_per_process.py, docs/benchmarks.md).
if(COMUTAR_BUILD_TESTS)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME bench_robots_per_process_smoke
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/robots_per_process.py --build ${PROJECT_BINARY_DIR}
            --robots 3 --per-process 1,3 --duration 8 --domain 66)
  set_tests_properties(bench_robots_per_process_smoke PROPERTIES LABELS "slow;bench;dds" TIMEOUT 180)
endif()
