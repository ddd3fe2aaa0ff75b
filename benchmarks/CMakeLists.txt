# Benchmarks (LOOKAROUND_BUILD_BENCHMARKS=ON): one folder each, Google Benchmark or programs that
# print their own figures. Never run as tests.
find_package(benchmark REQUIRED)
# Every program here may include support/*.hpp (the FP32 peak, peak memory, timing, random viewgrids).
include_directories(${CMAKE_CURRENT_SOURCE_DIR})
file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT children)
foreach(child IN LISTS children)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
    add_subdirectory(${child})
  endif()
endforeach()
