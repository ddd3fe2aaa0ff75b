# Seconds per validation pass of a training stage (objects geometry, the examples' setting).
add_executable(lookaround_bench_validation validation.cpp)
target_link_libraries(lookaround_bench_validation PRIVATE lookaround::lookaround)
lookaround_warnings(lookaround_bench_validation)
