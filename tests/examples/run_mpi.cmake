# The scenes example under mpirun: 2 ranks give the 1-process run's results table, rank 0 alone
# prints it, and ranks whose data differ stop at start with a message naming the rank.
# -DMPIRUN=<mpirun and its root/oversubscribe flags> -DPROGRAM=<example> -DOUT=<folder>
set(flags --quick --quiet --no-transfer --train 16 --test 1 --micro-batches 4 --threads 1)
foreach(np 2 1)
  file(REMOVE_RECURSE ${OUT}_${np})
  execute_process(COMMAND ${MPIRUN} -np ${np} ${PROGRAM} ${flags} --out ${OUT}_${np}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr TIMEOUT 1800)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${np} rank(s) failed (${rc}):\n${stdout}\n${stderr}")
  endif()
  if(NOT stderr MATCHES "${np} rank\\(s\\) x 1 thread")
    message(FATAL_ERROR "${np} rank(s): the rank count is not printed:\n${stderr}")
  endif()
  string(REGEX MATCHALL "\\| lookaround \\|" rows "${stdout}")
  list(LENGTH rows n)
  if(NOT n EQUAL 1)
    message(FATAL_ERROR "${np} rank(s): the results table appears ${n} times:\n${stdout}")
  endif()
  file(READ ${OUT}_${np}/results.json json_${np})
endforeach()
if(NOT json_2 STREQUAL json_1)
  message(FATAL_ERROR "2 ranks and 1 give different results:\n${json_2}\n${json_1}")
endif()

list(GET MPIRUN 0 mpirun_exe)
list(SUBLIST MPIRUN 1 -1 mpirun_flags)
execute_process(COMMAND ${mpirun_exe} ${mpirun_flags} -np 1 ${PROGRAM} ${flags} --seed 1
                        --out ${OUT}_mismatch : -np 1 ${PROGRAM} ${flags} --seed 2
                        --out ${OUT}_mismatch
                RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr TIMEOUT 120)
if(rc EQUAL 0 OR NOT "${stdout}${stderr}" MATCHES "dataset of rank\\(s\\) 1 differs")
  message(FATAL_ERROR "different data on rank 1 was not refused (${rc}):\n${stdout}\n${stderr}")
endif()
