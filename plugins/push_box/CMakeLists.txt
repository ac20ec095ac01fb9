comutar_add_plugin(comutar_push_box SOURCES push_box.cpp INSTALL)
if(COMUTAR_BUILD_TESTS)
  comutar_add_plugin_test(push_box LIBRARIES comutar_sim)
endif()
