# lookaround_warnings(target): the warning set every target we compile is held to.
function(lookaround_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endfunction()
