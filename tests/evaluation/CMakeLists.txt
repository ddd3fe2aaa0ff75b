# The evaluator, its results files and its pictures (PNG needs libstb).
if(TARGET lookaround::stb)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  lookaround_add_test(test_evaluation ${sources} LIBS lookaround::stb)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # Under the sanitizers with -march=native GCC 12 reports -Wuninitialized inside its own
    # AVX-512 intrinsics (Eigen's ptranspose, reached through the model); the code is fine.
    target_compile_options(test_evaluation PRIVATE -Wno-uninitialized)
  endif()
endif()
