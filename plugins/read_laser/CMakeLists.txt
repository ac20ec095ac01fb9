comutar_add_plugin(comutar_read_laser SOURCES read_laser.cpp INSTALL)
if(COMUTAR_BUILD_TESTS)
  comutar_add_plugin_test(read_laser)
endif()
