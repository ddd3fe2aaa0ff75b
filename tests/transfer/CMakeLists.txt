# Transfer tasks: task heads and losses, metrics, pose estimation, the harness, supervised policy.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
lookaround_add_test(test_transfer ${sources})
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # As in test_evaluation: GCC 12's false -Wuninitialized in its AVX-512 intrinsics (Eigen's
  # ptranspose, reached through the model) under the sanitizers with -march=native.
  target_compile_options(test_transfer PRIVATE -Wno-uninitialized)
endif()
