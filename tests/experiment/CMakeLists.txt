# The paper's protocol as a library type: stage records, and a tiny run that resumes (PNG output
# needs libstb).
if(TARGET lookaround::stb)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  lookaround_add_test(test_experiment ${sources} LIBS lookaround::stb COST 30)
endif()
