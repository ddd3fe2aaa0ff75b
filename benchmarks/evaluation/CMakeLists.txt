# Episodes per second of the evaluation protocol (sun360, T = 4, every start view).
add_executable(lookaround_bench_evaluation evaluation.cpp)
target_link_libraries(lookaround_bench_evaluation PRIVATE lookaround::lookaround)
lookaround_warnings(lookaround_bench_evaluation)
