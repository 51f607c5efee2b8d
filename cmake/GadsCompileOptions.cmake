# gads_target_defaults(<target>): warnings and language level for a GADS target.
function(gads_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_compile_options(${target} PRIVATE
    $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-deprecated-copy -Wno-class-memaccess>)
endfunction()

# gads_enable_sanitizers(<list>): compile and link every target below this
# directory with the given sanitizers ("address,undefined" or "thread"; empty:
# none). Called once from the top-level CMakeLists.txt, before any target.
# - UBSan stops at the first finding (-fno-sanitize-recover), so a test fails.
# - GCC only: -fno-sanitize=vptr. GCC 12's vptr instrumentation of a call
#   through a pointer to member, `(subs->handler->*subs->handlerMethod)(...)`
#   in LCM's own header (lcm-cpp-impl.hpp), loads the wrong object and reports
#   "invalid vptr" on every LCM message, then calls the handler on null. A
#   10-line program that subscribes once over memq:// shows it; clang 14's vptr
#   check and GCC without -fsanitize=vptr run the same program cleanly. Every
#   other UBSan check stays on. docs/reliability.md has the reproducer.
# - GCC only: -Wno-maybe-uninitialized -Wno-mismatched-new-delete. With the
#   instrumentation GCC 12 warns inside <regex> and on the allocation-counting
#   operator new/delete of quality_model_test; the release build keeps both
#   warnings, and ASan checks new/delete pairing at run time.
function(gads_enable_sanitizers sanitizers)
  if(sanitizers STREQUAL "")
    return()
  endif()
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    message(FATAL_ERROR "GADS_SANITIZE needs GCC or Clang, not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  if(NOT sanitizers MATCHES "^(address,undefined|address|undefined|thread)$")
    message(FATAL_ERROR "GADS_SANITIZE='${sanitizers}': expected 'address,undefined' or 'thread'")
  endif()
  set(flags -fsanitize=${sanitizers} -fno-omit-frame-pointer)
  if(sanitizers MATCHES "undefined")
    list(APPEND flags -fno-sanitize-recover=undefined)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      list(APPEND flags -fno-sanitize=vptr)
    endif()
  endif()
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    list(APPEND flags -Wno-maybe-uninitialized -Wno-mismatched-new-delete)
  endif()
  add_compile_options(${flags})
  add_link_options(-fsanitize=${sanitizers})
  message(STATUS "gads: sanitizers ${sanitizers}")
endfunction()
