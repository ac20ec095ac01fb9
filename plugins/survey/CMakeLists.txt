comutar_add_plugin(comutar_survey SOURCES survey.cpp INSTALL)
if(COMUTAR_BUILD_TESTS)
  comutar_add_plugin_test(survey)
endif()
