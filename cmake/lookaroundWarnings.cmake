# lookaround_warnings(target): the warning set every target we compile is held to.
function(lookaround_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12 reports -Wmaybe-uninitialized inside its own AVX-512 intrinsics (as Eigen uses them
    # under -march=native) and inside libstdc++ under the sanitizers, on code that is fine.
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
    if(LOOKAROUND_SANITIZE)
      # Under the sanitizers it also reports -Wuninitialized in those intrinsics; the normal
      # build keeps that warning as an error.
      target_compile_options(${target} PRIVATE -Wno-uninitialized)
    endif()
  endif()
endfunction()
