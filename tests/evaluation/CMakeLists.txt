# The evaluator, its results files and its pictures (PNG needs libstb).
if(TARGET lookaround::stb)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  lookaround_add_test(test_evaluation ${sources} LIBS lookaround::stb)
endif()
