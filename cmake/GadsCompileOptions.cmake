# gads_target_defaults(<target>): warnings and language level for a GADS target.
function(gads_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_compile_options(${target} PRIVATE
    $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-deprecated-copy -Wno-class-memaccess>)
endfunction()
