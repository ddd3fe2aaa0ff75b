find_package(Catch2 2 REQUIRED)
include(Catch)

# One Catch2 main for every test program, compiled once.
add_library(lookaround_catch_main STATIC catch_main.cpp)
target_link_libraries(lookaround_catch_main PUBLIC Catch2::Catch2 lookaround::lookaround)
target_include_directories(lookaround_catch_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
lookaround_warnings(lookaround_catch_main)
# Catch2's runner needs no speed, and at -O3 it cost 27 s of CPU (17 s at -O1). Nor does it
# need the sanitizers (they check our code; the tests' code is instrumented): instrumented it
# cost 56 s of CPU, 15 s without.
target_compile_options(lookaround_catch_main PRIVATE -O1)
if(LOOKAROUND_SANITIZE)
  target_compile_options(lookaround_catch_main PRIVATE -fno-sanitize=all -g0)
endif()

# Each test program is compiled as ONE translation unit (a unity build of its folder): most of a
# test file's compile time went to parsing Catch2, Eigen and the library and to instantiating and
# optimising the same kernels and layers as the other files of its folder. So names at file
# scope, anonymous namespaces included, must differ between the files of one folder.
option(LOOKAROUND_UNITY_TESTS "Compile each test program as one translation unit" ON)

# lookaround_add_test(name src... [LIBS lib...] [COST c]): one test program per library folder;
# each TEST_CASE becomes a CTest. Fixtures live in tests/fixtures/ (LOOKAROUND_FIXTURES_DIR).
# COST (CTest's property, default 0): a fresh build directory has no timings yet, so ctest -j
# starts tests in the order they were defined; programs with minutes-long cases say so, and
# ctest starts them first instead of leaving one of them running alone at the end.
function(lookaround_add_test name)
  cmake_parse_arguments(arg "" "COST" "LIBS" ${ARGN})
  if(NOT DEFINED arg_COST)
    set(arg_COST 0)
  endif()
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE lookaround_catch_main ${arg_LIBS})
  target_compile_definitions(${name} PRIVATE
    LOOKAROUND_FIXTURES_DIR="${PROJECT_SOURCE_DIR}/tests/fixtures")
  lookaround_warnings(${name})
  if(LOOKAROUND_UNITY_TESTS)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  endif()
  set_property(GLOBAL APPEND PROPERTY LOOKAROUND_TEST_TARGETS ${name})
  catch_discover_tests(${name} TEST_PREFIX "${name}." PROPERTIES TIMEOUT 900 COST ${arg_COST})
endfunction()

# Every folder with a CMakeLists.txt holds the tests of the library folder of the same name.
file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT children)
foreach(child IN LISTS children)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
    add_subdirectory(${child})
  endif()
endforeach()

# `cmake --build <dir> --target lookaround_tests` builds the test programs (and the programs they
# run) without the examples: what the sanitizer run needs.
get_property(test_targets GLOBAL PROPERTY LOOKAROUND_TEST_TARGETS)
add_custom_target(lookaround_tests)
add_dependencies(lookaround_tests ${test_targets})
