# The rollout engine and the (viewgrid, start view) enumerator.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
lookaround_add_test(test_rollout ${sources})
