comutar_add_plugin(comutar_localize SOURCES localize.cpp INSTALL)
if(COMUTAR_BUILD_TESTS)
  comutar_add_plugin_test(localize)
endif()
