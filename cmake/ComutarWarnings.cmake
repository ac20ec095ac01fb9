# One place for compiler warnings: every comutar target calls comutar_set_warnings().
function(comutar_set_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
    -Wconversion -Wno-sign-conversion)
  if(COMUTAR_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
