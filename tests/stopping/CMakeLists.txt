# The error head, its fitting, the stopping rule and episodes, and the stopping table and plot
# (PNG needs libstb).
if(TARGET lookaround::stb)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  lookaround_add_test(test_stopping ${sources} LIBS lookaround::stb)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # As test_evaluation: GCC 12 under the sanitizers warns inside its own AVX-512 intrinsics.
    target_compile_options(test_stopping PRIVATE -Wno-uninitialized)
  endif()
endif()
