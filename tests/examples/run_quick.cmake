# Runs an example with --quick and checks the run folder it promises.
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${PROGRAM} --quick --quiet --out ${OUT} RESULT_VARIABLE rc
                OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${PROGRAM} --quick failed (${rc}):\n${stdout}\n${stderr}")
endif()
foreach(method one-view rnd-actions large-action peek-saliency horizon-sweep lookaround
               lookaround\\+spl-reward lookaround\\+spl-demo)
  if(NOT stdout MATCHES "\\| ${method} \\| [0-9]")
    message(FATAL_ERROR "the results table has no row for ${method}:\n${stdout}")
  endif()
endforeach()
foreach(f run.json results.json results.csv error_vs_glimpse.png episode_0.png episodes.md one_view.csv
          trajectories.json behaviour.md behaviour.json behaviour.png
          rnd_actions.csv lookaround.csv lookaround_best.ckpt convergence.png convergence.csv
          lookaround_spl_reward.csv lookaround_spl_demo.csv sidekick_reward_map.png
          sidekick_coverage.png transfer.md transfer.json)
  if(NOT EXISTS ${OUT}/${f})
    message(FATAL_ERROR "the run folder lacks ${f}")
  endif()
endforeach()
# Each table carries the build that made it: run.json's version and commit.
file(READ ${OUT}/run.json run)
file(READ ${OUT}/transfer.json transfer)
string(JSON run_commit GET "${run}" commit)
string(JSON transfer_commit GET "${transfer}" commit)
string(JSON transfer_version GET "${transfer}" version)
string(JSON run_version GET "${run}" version)
if(NOT transfer_commit STREQUAL run_commit OR NOT transfer_version STREQUAL run_version)
  message(FATAL_ERROR "transfer.json's commit and version are not run.json's:\n${transfer}")
endif()
file(READ ${OUT}/results.json json)
string(JSON average GET "${json}" methods lookaround average)
string(JSON per_t LENGTH "${json}" methods lookaround per_t)
if(NOT per_t EQUAL 4)
  message(FATAL_ERROR "results.json: lookaround per_t has ${per_t} entries, expected 4")
endif()
message(STATUS "lookaround average ${average}")
