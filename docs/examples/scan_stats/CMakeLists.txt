# A comutar action plugin built outside the comutar tree, against the installed package.
cmake_minimum_required(VERSION 3.20)
project(scan_stats LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(comutar 0.1 REQUIRED)
comutar_add_plugin(scan_stats SOURCES scan_stats.cpp)
