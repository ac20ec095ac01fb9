# comutar_sim: the kinematic world. It uses the SDK's plain types and device interfaces
# (header-only) and never DDS: it links no comutar library, only nlohmann-json and Eigen (the
# box contacts' least-norm solve).
add_library(comutar_sdk_headers INTERFACE)
target_include_directories(comutar_sdk_headers INTERFACE ${PROJECT_SOURCE_DIR}/core/include)

add_library(comutar_sim STATIC src/world.cpp src/simulator.cpp)
target_include_directories(comutar_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(comutar_sim PUBLIC comutar_sdk_headers PRIVATE nlohmann_json::nlohmann_json Eigen3::Eigen)
comutar_set_warnings(comutar_sim)
