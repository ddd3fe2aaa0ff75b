# The paper's protocol as a library type: stage records, run.json and its resume check, and a
# tiny run that resumes (PNG output needs libstb).
if(TARGET lookaround::stb)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  lookaround_add_test(test_experiment ${sources} LIBS lookaround::stb COST 30)
  # test_run_record.cpp compares lookaround::version() with this.
  target_compile_definitions(test_experiment PRIVATE
                             LOOKAROUND_PROJECT_VERSION="${PROJECT_VERSION}")
endif()
