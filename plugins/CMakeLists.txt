# Action plugins of the paper's Table II. Each folder: one .cpp, a comutar_add_plugin call, a test.
add_subdirectory(read_laser)
add_subdirectory(localize)
add_subdirectory(detect_obstacle)
add_subdirectory(avoid_obstacle)
add_subdirectory(relay_data)
add_subdirectory(transport)
add_subdirectory(survey)
