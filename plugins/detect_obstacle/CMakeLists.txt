comutar_add_plugin(comutar_detect_obstacle SOURCES detect_obstacle.cpp INSTALL)
if(COMUTAR_BUILD_TESTS)
  comutar_add_plugin_test(detect_obstacle)
endif()
