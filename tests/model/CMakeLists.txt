file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The whole-model finite-difference check takes a minute under the sanitizers.
lookaround_add_test(test_model ${sources} COST 30)
