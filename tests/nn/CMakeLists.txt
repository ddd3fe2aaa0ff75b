# Every test_*.cpp here is part of the nn test program.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
lookaround_add_test(test_nn ${sources})
