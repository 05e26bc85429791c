# Strict warnings for the project's own targets only (never for third-party code).
function(ik6r_strict_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wconversion -Wshadow)
  if(IK6R_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
