# lookaround_warnings(target): the warning set every target we compile is held to.
function(lookaround_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12 reports -Wmaybe-uninitialized inside its own AVX-512 intrinsics (as Eigen uses them
    # under -march=native) and inside libstdc++ under the sanitizers, on code that is fine.
    # Every other warning stays an error.
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
endfunction()
