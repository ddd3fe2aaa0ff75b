# Forward + backward of every layer of the published network at batch 32, with GFLOP/s.
add_executable(bench_layers bench_layers.cpp)
target_link_libraries(bench_layers PRIVATE lookaround::lookaround benchmark::benchmark)
lookaround_warnings(bench_layers)
