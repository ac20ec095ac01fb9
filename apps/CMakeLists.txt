add_subdirectory(comutar)
