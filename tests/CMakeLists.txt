find_package(Catch2 2 REQUIRED)
include(Catch)

# One Catch2 main for every test program, compiled once.
add_library(lookaround_catch_main STATIC catch_main.cpp)
target_link_libraries(lookaround_catch_main PUBLIC Catch2::Catch2 lookaround::lookaround)
lookaround_warnings(lookaround_catch_main)

# lookaround_add_test(name src...): one test program per library folder, each TEST_CASE a CTest.
function(lookaround_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE lookaround_catch_main)
  target_compile_definitions(${name} PRIVATE
    LOOKAROUND_FIXTURES_DIR="${PROJECT_SOURCE_DIR}/tests/fixtures")
  lookaround_warnings(${name})
  catch_discover_tests(${name} TEST_PREFIX "${name}." PROPERTIES TIMEOUT 300)
endfunction()

lookaround_add_test(test_geometry geometry/test_geometry.cpp geometry/test_action_space.cpp)
lookaround_add_test(test_viewgrid viewgrid/test_viewgrid_batch.cpp viewgrid/test_transforms.cpp)
lookaround_add_test(test_env env/test_look_around_env.cpp)
lookaround_add_test(test_data data/test_dataset.cpp)

add_subdirectory(compile_fail)
add_subdirectory(consumer)
