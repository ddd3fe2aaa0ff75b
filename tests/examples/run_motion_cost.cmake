# Runs the scenes example with --quick --motion-cost azimuth-dear:2 and checks that the cost is
# recorded in run.json and that motion_cost.md lists each method's travel and its cost, priced
# at 2e-3 per azimuth step and 0.5e-3 per elevation step.
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${PROGRAM} --quick --quiet --motion-cost azimuth-dear:2 --no-sidekicks
                        --no-transfer --episode-pictures 0 --out ${OUT}
                RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${PROGRAM} --motion-cost failed (${rc}):\n${stdout}\n${stderr}")
endif()
file(READ ${OUT}/run.json run)
foreach(key "train.loss.motion_cost.azimuth\": 0.002" "train.loss.motion_cost.elevation\": 0.0005")
  string(FIND "${run}" "${key}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "run.json does not record ${key}:\n${run}")
  endif()
endforeach()
if(NOT EXISTS ${OUT}/motion_cost.md)
  message(FATAL_ERROR "--motion-cost: the run folder lacks motion_cost.md")
endif()
file(READ ${OUT}/motion_cost.md table)
set(n "([0-9]+\\.[0-9]+)")
foreach(method rnd-actions lookaround)
  if(NOT table MATCHES "\\| ${method} \\| ${n} \\| ${n} \\| ${n} \\| ${n} \\|")
    message(FATAL_ERROR "motion_cost.md has no row for ${method}:\n${table}")
  endif()
  # cost x1000 = 2 * azimuth steps + 0.5 * elevation steps: in hundredths, to rounding
  string(REPLACE "." "" az ${CMAKE_MATCH_2})
  string(REPLACE "." "" el ${CMAKE_MATCH_3})
  string(REPLACE "." "" cost ${CMAKE_MATCH_4})
  math(EXPR off "${cost} - (2 * ${az} + ${el} / 2)")
  if(off GREATER 2 OR off LESS -2)
    message(FATAL_ERROR "motion_cost.md: ${method}'s cost ${CMAKE_MATCH_4} is not 2 x "
                        "${CMAKE_MATCH_2} + 0.5 x ${CMAKE_MATCH_3}:\n${table}")
  endif()
endforeach()
