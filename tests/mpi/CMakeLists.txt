# MPI tests (LOOKAROUND_WITH_MPI only), each run through mpirun on 2 ranks (mpi.ranks on 4): as root
# (--allow-run-as-root) and on 2 cores (--oversubscribe). Not catch_discover_tests: every case
# needs mpirun, so the cases are registered by tag.
if(NOT LOOKAROUND_WITH_MPI)
  return()
endif()

add_executable(test_mpi mpi_main.cpp test_data_parallel.cpp test_reduce_pieces.cpp
                        test_sharded_evaluation.cpp test_sharded_tables.cpp
                        test_sharded_transfer.cpp)
target_link_libraries(test_mpi PRIVATE Catch2::Catch2 lookaround::mpi)
target_include_directories(test_mpi PRIVATE ${PROJECT_SOURCE_DIR}/tests)
lookaround_warnings(test_mpi)
if(LOOKAROUND_UNITY_TESTS)
  set_target_properties(test_mpi PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  # Catch2's runner needs no speed (tests/CMakeLists.txt says why).
  set_source_files_properties(mpi_main.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON
                              COMPILE_OPTIONS -O1)
endif()
set_property(GLOBAL APPEND PROPERTY LOOKAROUND_TEST_TARGETS test_mpi)

set(lookaround_mpirun ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe
    ${MPIEXEC_NUMPROC_FLAG} 2)
foreach(tag training evaluation sidekicks transfer)
  add_test(NAME mpi.${tag} COMMAND ${lookaround_mpirun} $<TARGET_FILE:test_mpi> "[mpi][${tag}]")
  set_tests_properties(mpi.${tag} PROPERTIES TIMEOUT 300 PROCESSORS 2)
endforeach()
# The ordered reduce-scatter on 1, 2, 3 and 4 ranks, all inside one 4-rank job (sub-communicators
# of its first n ranks); a few seconds.
add_test(NAME mpi.ranks
         COMMAND ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe ${MPIEXEC_NUMPROC_FLAG} 4
                 $<TARGET_FILE:test_mpi> "[mpi][ranks]")
set_tests_properties(mpi.ranks PROPERTIES TIMEOUT 300 PROCESSORS 2)
add_test(NAME mpi.kill
         COMMAND ${CMAKE_COMMAND} "-DMPIRUN=${lookaround_mpirun}"
                 -DTEST=$<TARGET_FILE:test_mpi> -DDIR=${CMAKE_CURRENT_BINARY_DIR}/kill_run
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_kill.cmake)
set_tests_properties(mpi.kill PROPERTIES TIMEOUT 300 PROCESSORS 2)
if(LOOKAROUND_SANITIZE)
  # OpenMPI leaves ~120 kB of its start-up allocations unfreed (every leak stack ends in libmpi,
  # open-pal or their plugins, none in ours), so LeakSanitizer is off here; ASan's other checks
  # and UBSan stay on, and the same library code runs with leak checks in test_training.
  set_tests_properties(mpi.training mpi.evaluation mpi.sidekicks mpi.transfer mpi.ranks mpi.kill
                       PROPERTIES ENVIRONMENT
                       "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()
