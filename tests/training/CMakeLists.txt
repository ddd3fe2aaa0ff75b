file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# Its learning cases train real models: the slowest cases of the suite (minutes under the
# sanitizers), so ctest starts them first.
lookaround_add_test(test_training ${sources} COST 60)
