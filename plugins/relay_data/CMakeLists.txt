comutar_add_plugin(comutar_relay_data SOURCES relay_data.cpp INSTALL)
if(COMUTAR_BUILD_TESTS)
  comutar_add_plugin_test(relay_data)
endif()
