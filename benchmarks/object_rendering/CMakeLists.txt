# Object rendering throughput: a plain program that prints its figures.
add_executable(lookaround_bench_object_rendering object_rendering.cpp)
target_link_libraries(lookaround_bench_object_rendering PRIVATE lookaround::lookaround)
lookaround_warnings(lookaround_bench_object_rendering)
