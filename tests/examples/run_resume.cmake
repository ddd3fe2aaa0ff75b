# run.json and --resume's check on the scenes example at the smallest sizes: a 2-thread run
# records its settings and build; resumed with another --lr it stops before any work naming the
# setting; with --threads 1 it resumes every stage and gives the same table; a folder without
# run.json (made before it existed) resumes with a warning. -DPROGRAM=<example> -DOUT=<folder>
# One start view (centre): the evaluation, most of a resumed run, in 1 s instead of 10.
set(flags --quick --quiet --no-transfer --no-sidekicks --train 16 --test 1 --eval-starts centre
          --out ${OUT})
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${PROGRAM} ${flags} --threads 2 RESULT_VARIABLE rc ERROR_VARIABLE err
                OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the first run failed (${rc}):\n${err}")
endif()
file(READ ${OUT}/run.json run)
file(READ ${OUT}/results.json results)
foreach(key version commit compiler kernels started ended threads ranks)
  string(JSON ${key} GET "${run}" ${key})
endforeach()
string(JSON lr GET "${run}" settings train.lr)
string(JSON seconds GET "${run}" stage_seconds lookaround)
string(JSON results_commit GET "${results}" commit)
string(JSON results_version GET "${results}" version)
if(NOT threads EQUAL 2 OR NOT ranks EQUAL 1 OR NOT lr EQUAL 0.0003 OR NOT seconds GREATER 0
   OR NOT version MATCHES "^[0-9]+\\.[0-9]+\\.[0-9]+$" OR commit STREQUAL ""
   OR NOT results_commit STREQUAL commit OR NOT results_version STREQUAL version
   OR NOT ended MATCHES "^20[0-9-]+T[0-9:]+Z$")
  message(FATAL_ERROR "run.json or results.json lacks what it promises:\n${run}\n${results}")
endif()

# Another learning rate: refused before any work (run.json untouched, nothing trained or read).
execute_process(COMMAND ${PROGRAM} ${flags} --resume --lr 0.001 RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(READ ${OUT}/run.json after)
if(rc EQUAL 0 OR NOT err MATCHES "train\\.lr = 0\\.0003, this run has train\\.lr = 0\\.001"
   OR NOT after STREQUAL run OR out MATCHES "lookaround")
  message(FATAL_ERROR "--resume --lr 0.001 was not refused at once (${rc}):\n${out}\n${err}")
endif()

# One thread instead of two: every stage resumes, the same digits.
execute_process(COMMAND ${PROGRAM} ${flags} --resume --threads 1 RESULT_VARIABLE rc
                ERROR_VARIABLE err OUTPUT_QUIET)
file(READ ${OUT}/run.json run)
file(READ ${OUT}/results.json again)
string(JSON threads GET "${run}" threads)
string(JSON resumed LENGTH "${run}" resumed_stages)
if(NOT rc EQUAL 0 OR NOT threads EQUAL 1 OR NOT resumed EQUAL 3 OR NOT again STREQUAL results)
  message(FATAL_ERROR "--resume --threads 1 (${rc}, threads ${threads}, ${resumed} stages "
                      "resumed):\n${err}\n${results}\n${again}")
endif()

# A folder from before run.json: resumes, with a warning.
file(REMOVE ${OUT}/run.json)
execute_process(COMMAND ${PROGRAM} ${flags} --resume RESULT_VARIABLE rc ERROR_VARIABLE err
                OUTPUT_QUIET)
if(NOT rc EQUAL 0 OR NOT err MATCHES "warning: .* has no run\\.json" OR NOT EXISTS ${OUT}/run.json)
  message(FATAL_ERROR "a folder without run.json did not resume with a warning (${rc}):\n${err}")
endif()

# --recipe published: the paper's recipe in one flag (run.json holds its settings), and a
# folder made with it refuses to resume under the default recipe.
set(pub ${OUT}_published)
file(REMOVE_RECURSE ${pub})
string(REPLACE "${OUT}" "${pub}" pub_flags "${flags}")
execute_process(COMMAND ${PROGRAM} ${pub_flags} --recipe published RESULT_VARIABLE rc
                ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "--recipe published failed (${rc}):\n${err}")
endif()
file(READ ${pub}/run.json run)
string(JSON lr GET "${run}" settings train.lr)
string(JSON entropy GET "${run}" settings train.loss.entropy_coeff)
string(JSON pole GET "${run}" settings model.pole_prior)
string(JSON starts GET "${run}" settings train.val_starts)
string(JSON forget TYPE "${run}" settings train.memory_forget_bias)
if(NOT lr EQUAL 0.0001 OR NOT entropy EQUAL 0.0001 OR NOT pole EQUAL 0 OR NOT starts EQUAL 1
   OR NOT forget STREQUAL "NULL")
  message(FATAL_ERROR "--recipe published did not run the published recipe:\n${run}")
endif()
execute_process(COMMAND ${PROGRAM} ${pub_flags} --resume RESULT_VARIABLE rc ERROR_VARIABLE err
                OUTPUT_QUIET)
if(rc EQUAL 0 OR NOT err MATCHES "train\\.lr = 0\\.0001, this run has train\\.lr = 0\\.0003")
  message(FATAL_ERROR "a published-recipe folder resumed under the default recipe (${rc}):\n${err}")
endif()
file(REMOVE_RECURSE ${pub})
