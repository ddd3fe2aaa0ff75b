# Data-parallel training over MPI (LOOKAROUND_WITH_MPI): iterations per second at a process
# and thread count, and the cost of the step's gather.
if(LOOKAROUND_WITH_MPI)
  add_executable(lookaround_bench_mpi data_parallel.cpp)
  target_link_libraries(lookaround_bench_mpi PRIVATE lookaround::mpi)
  lookaround_warnings(lookaround_bench_mpi)
endif()
