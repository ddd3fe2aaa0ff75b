# Runs an example with --quick --stopping (thresholds given, +inf among them) and checks that
# the stopping stage wrote its table, JSON and plot, and that the table holds every threshold.
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${PROGRAM} --quick --quiet --no-sidekicks --no-transfer
                        --episode-pictures 0 --stopping 30,15,8,inf --out ${OUT}
                RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${PROGRAM} --stopping failed (${rc}):\n${stdout}\n${stderr}")
endif()
foreach(f stopping.md stopping.json stopping.png)
  if(NOT EXISTS ${OUT}/${f})
    message(FATAL_ERROR "--stopping: the run folder lacks ${f}")
  endif()
endforeach()
file(READ ${OUT}/stopping.md md)
foreach(threshold 30 15 8 inf)
  if(NOT md MATCHES "\n\\| ${threshold} \\| [0-9.]+ \\|")
    message(FATAL_ERROR "stopping.md has no row for threshold ${threshold}:\n${md}")
  endif()
endforeach()
# +inf stops every episode after its first glimpse.
if(NOT md MATCHES "\n\\| inf \\| 1.00 \\|")
  message(FATAL_ERROR "stopping.md: threshold inf should use exactly 1 glimpse:\n${md}")
endif()
if(NOT md MATCHES "(Yes|No): ")
  message(FATAL_ERROR "stopping.md states no verdict:\n${md}")
endif()
