cmake_minimum_required(VERSION 3.25)
project(comutar VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "CoMutaR: multi-robot task allocation and coordination on DDS")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(COMUTAR_WERROR "Treat warnings as errors (CI sets this)" OFF)
option(COMUTAR_BUILD_TESTS "Build the test suite" ON)
option(COMUTAR_BUILD_BENCH "Build the benchmarks (needs Google Benchmark)" ON)
option(COMUTAR_BUILD_INTEROP_TESTS "Build the Cyclone DDS interoperability tests (needs Cyclone DDS)" ON)
option(COMUTAR_THREAD_SAFETY "Check the lock annotations with clang's -Wthread-safety (needs clang)" OFF)
if(COMUTAR_THREAD_SAFETY AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "COMUTAR_THREAD_SAFETY needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
# libFuzzer harnesses of the parsers and decoders (test/fuzz): everything is built with
# AddressSanitizer and UndefinedBehaviorSanitizer and libFuzzer's coverage, so build only the fuzz_*
# targets in such a tree.
option(COMUTAR_FUZZ "Build the libFuzzer harnesses of test/fuzz (needs clang)" OFF)
if(COMUTAR_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "COMUTAR_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-O1 -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# ThreadSanitizer (docs/architecture.md, "Threads"): a tree of its own, for the DDS tests. Fast DDS
# itself is Debian's, not instrumented: its locks are seen (they are pthread's), its atomics are not.
option(COMUTAR_TSAN "Build with ThreadSanitizer (a tree of its own)" OFF)
if(COMUTAR_TSAN)
  add_compile_options(-O1 -g1 -fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
# Installed binaries find libcomutar_core next door.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
include(ComutarWarnings)
include(ComutarPlugin)
include(ComutarIdl)

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)  # DDS Security's certificates (core/src/security)
# cpp-httplib as Debian builds it (a shared library with OpenSSL, zlib and brotli support): its
# pkg-config flags must be used, they change the library's classes.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# Plugins land next to each other so manifests and tests find them in one folder.
# The build tree mirrors the install tree (bin/, <libdir>/comutar/plugins/) so that the
# comutar executable finds the plugins shipped beside it in both.
set(COMUTAR_INSTALL_PLUGIN_DIR "${CMAKE_INSTALL_LIBDIR}/comutar/plugins")
set(COMUTAR_PLUGIN_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${COMUTAR_INSTALL_PLUGIN_DIR}")

if(COMUTAR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  include(ComutarTesting)
endif()

add_subdirectory(idl)
add_subdirectory(core)
add_subdirectory(sim)
if(COMUTAR_BUILD_TESTS)
  add_subdirectory(test/support)
endif()
add_subdirectory(plugins)
add_subdirectory(apps)
if(COMUTAR_BUILD_TESTS)
  add_subdirectory(test)
endif()

if(COMUTAR_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(COMUTAR_FUZZ)
  add_subdirectory(test/fuzz)
endif()

include(ComutarPackage)
