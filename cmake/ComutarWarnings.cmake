# One place for compiler warnings: every comutar target calls comutar_set_warnings().
function(comutar_set_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
    -Wconversion -Wno-sign-conversion)
  if(COMUTAR_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  # The lock annotations of core/src/model/sync.hpp, checked by clang (the thread_safety build).
  if(COMUTAR_THREAD_SAFETY)
    target_compile_options(${target} PRIVATE -Wthread-safety -Werror=thread-safety)
  endif()
endfunction()
