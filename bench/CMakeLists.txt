# Benchmarks: figures printed by harnesses, never asserted in tests. The baseline in
# data_plane_latency uses Fast DDS directly, on purpose: it is what the data plane is measured against.
add_executable(data_plane_latency data_plane_latency.cpp)
target_link_libraries(data_plane_latency PRIVATE comutar_host comutar_msgs fastrtps fastcdr)
comutar_set_warnings(data_plane_latency)

if(COMUTAR_BUILD_TESTS)
  # A short run so that the harness itself keeps working; label `slow` keeps it out of the default run.
  add_test(NAME bench_data_plane_smoke COMMAND data_plane_latency --samples 200 --rounds 1 --domain 226)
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
