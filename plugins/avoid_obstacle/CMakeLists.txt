comutar_add_plugin(comutar_avoid_obstacle SOURCES avoid_obstacle.cpp INSTALL)
if(COMUTAR_BUILD_TESTS)
  comutar_add_plugin_test(avoid_obstacle)
endif()
