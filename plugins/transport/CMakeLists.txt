comutar_add_plugin(comutar_transport SOURCES transport.cpp INSTALL)
if(COMUTAR_BUILD_TESTS)
  comutar_add_plugin_test(transport)
endif()
