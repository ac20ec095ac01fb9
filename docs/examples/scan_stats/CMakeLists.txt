# A comutar action plugin built outside the comutar tree, against the installed package, with
# its tests (GoogleTest and the SDK's comutar/testing.hpp).
cmake_minimum_required(VERSION 3.20)
project(scan_stats LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(comutar 0.1 REQUIRED)
comutar_add_plugin(scan_stats SOURCES scan_stats.cpp)

find_package(GTest)
if(GTest_FOUND)
  enable_testing()
  add_executable(scan_stats_test scan_stats_test.cpp)
  target_link_libraries(scan_stats_test PRIVATE comutar::core GTest::gtest_main)
  add_test(NAME scan_stats_test COMMAND scan_stats_test)
endif()
