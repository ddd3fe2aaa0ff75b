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
  if(LOOKAROUND_SANITIZE)
    # Sanitized code at -O2 -g compiled 2.3x slower than at -O1 -g1 (a training test: 229 s of
    # CPU against 100 s) and ran no faster under ASan; -g1 still gives reports their function
    # names and source lines. A Debug build keeps its -O0 -g.
    target_compile_options(${target} PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O1 -g1>)
  endif()
endfunction()
