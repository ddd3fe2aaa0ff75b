# Data-parallel training over MPI (LOOKAROUND_WITH_MPI): iterations per second at a process
# and thread count, the cost of the step's exchange, and its bytes per rank.
if(LOOKAROUND_WITH_MPI)
  add_executable(lookaround_bench_mpi data_parallel.cpp)
  target_link_libraries(lookaround_bench_mpi PRIVATE lookaround::mpi)
  lookaround_warnings(lookaround_bench_mpi)
  # Bytes per rank of a step's gradient exchange, the ordered reduce-scatter against the gather.
  add_executable(lookaround_bench_mpi_exchange exchange_bytes.cpp)
  target_link_libraries(lookaround_bench_mpi_exchange PRIVATE lookaround::mpi)
  lookaround_warnings(lookaround_bench_mpi_exchange)
endif()
