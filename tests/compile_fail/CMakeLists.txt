# Each case instantiates something the library must reject at compile time. The test builds the
# (excluded-from-all) target and passes only if the build fails with the expected message.
function(lookaround_compile_fail name define expected)
  add_executable(${name} EXCLUDE_FROM_ALL bad_instantiation.cpp)
  target_link_libraries(${name} PRIVATE lookaround::lookaround)
  target_compile_definitions(${name} PRIVATE ${define})
  add_test(NAME compile_fail.${name}
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target ${name})
  set_tests_properties(compile_fail.${name} PROPERTIES
    PASS_REGULAR_EXPRESSION "${expected}" FAIL_REGULAR_EXPRESSION "Built target ${name}"
    TIMEOUT 120)
endfunction()

lookaround_compile_fail(bad_zero_elevations LOOKAROUND_BAD_ZERO_ELEVATIONS
  "number of elevations must be positive")
lookaround_compile_fail(bad_view_size LOOKAROUND_BAD_VIEW_SIZE "view size must be 4")
lookaround_compile_fail(bad_non_square LOOKAROUND_BAD_NON_SQUARE "views must be square")
lookaround_compile_fail(bad_even_actions LOOKAROUND_BAD_EVEN_ACTIONS "must be odd")
lookaround_compile_fail(bad_geometry_concept LOOKAROUND_BAD_GEOMETRY_CONCEPT
  "constraints not satisfied")
lookaround_compile_fail(bad_completion_model LOOKAROUND_BAD_COMPLETION_MODEL
  "M must satisfy lookaround::model::CompletionModel")
