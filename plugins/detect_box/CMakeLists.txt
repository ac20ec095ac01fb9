comutar_add_plugin(comutar_detect_box SOURCES detect_box.cpp INSTALL)
if(COMUTAR_BUILD_TESTS)
  comutar_add_plugin_test(detect_box LIBRARIES comutar_sim)
endif()
