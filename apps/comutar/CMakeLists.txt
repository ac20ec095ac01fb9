add_executable(comutar main.cpp commands.cpp)
target_link_libraries(comutar PRIVATE comutar_host CLI11::CLI11)
set_target_properties(comutar PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
comutar_set_warnings(comutar)
