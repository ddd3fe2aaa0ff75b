# Smoke runs of the two examples (--quick): the whole pipeline end to end on procedural data.
# Labelled "smoke" (ctest -L smoke runs just these); the sanitizer run leaves out every
# examples.* test, since it builds no examples. The longest tests of the Release run, so they
# start first (COST).
foreach(example sun360 modelnet)
  if(TARGET lookaround_${example})
    set(out ${CMAKE_CURRENT_BINARY_DIR}/${example}_quick)
    add_test(NAME examples.${example}_quick
             COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:lookaround_${example}> -DOUT=${out}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/run_quick.cmake)
    set_tests_properties(examples.${example}_quick PROPERTIES LABELS smoke TIMEOUT 600 COST 90)
  endif()
endforeach()

# The heuristics' own models (--own-baseline-models) on the scenes example.
if(TARGET lookaround_sun360)
  add_test(NAME examples.sun360_own_models_quick
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:lookaround_sun360>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sun360_own_models -P
                   ${CMAKE_CURRENT_SOURCE_DIR}/run_own_models.cmake)
  set_tests_properties(examples.sun360_own_models_quick PROPERTIES
                       LABELS smoke TIMEOUT 600 COST 90)
endif()

# --gan-refine (Fig. 5): its pictures and table, and every other result unchanged (~80 s).
if(TARGET lookaround_sun360)
  add_test(NAME examples.sun360_gan_quick
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:lookaround_sun360>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sun360_gan -P
                   ${CMAKE_CURRENT_SOURCE_DIR}/run_gan.cmake)
  set_tests_properties(examples.sun360_gan_quick PROPERTIES LABELS smoke TIMEOUT 600 COST 60)
endif()

# Stopping at an error threshold (--stopping): stopping.md, .json and .png are written.
if(TARGET lookaround_sun360)
  add_test(NAME examples.sun360_stopping_quick
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:lookaround_sun360>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sun360_stopping -P
                   ${CMAKE_CURRENT_SOURCE_DIR}/run_stopping.cmake)
  set_tests_properties(examples.sun360_stopping_quick PROPERTIES LABELS smoke TIMEOUT 600 COST 60)
endif()

# run.json, and --resume refusing other settings but not another thread count (~25 s).
if(TARGET lookaround_sun360)
  add_test(NAME examples.sun360_resume
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:lookaround_sun360>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sun360_resume -P
                   ${CMAKE_CURRENT_SOURCE_DIR}/run_resume.cmake)
  set_tests_properties(examples.sun360_resume PROPERTIES LABELS smoke TIMEOUT 600 COST 30)
endif()

# Bad flag values stop both examples at once with an error naming the flag (seconds, no data).
foreach(example sun360 modelnet)
  if(TARGET lookaround_${example})
    add_test(NAME examples.${example}_bad_flags
             COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:lookaround_${example}>
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${example}_bad_flags -P
                     ${CMAKE_CURRENT_SOURCE_DIR}/run_bad_flags.cmake)
    set_tests_properties(examples.${example}_bad_flags PROPERTIES TIMEOUT 120)
  endif()
endforeach()

# The scenes example on 2 MPI ranks against 1, and ranks with different data refused at start.
if(TARGET lookaround_sun360 AND TARGET lookaround::mpi)
  add_test(NAME examples.sun360_mpi
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:lookaround_sun360>
                   "-DMPIRUN=${MPIEXEC_EXECUTABLE};--allow-run-as-root;--oversubscribe"
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sun360_mpi
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_mpi.cmake)
  set_tests_properties(examples.sun360_mpi PROPERTIES LABELS smoke TIMEOUT 3600 PROCESSORS 2)
endif()

# A motion cost (--motion-cost) recorded in run.json and priced in motion_cost.md (~60 s).
if(TARGET lookaround_sun360)
  add_test(NAME examples.sun360_motion_cost_quick
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:lookaround_sun360>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sun360_motion_cost -P
                   ${CMAKE_CURRENT_SOURCE_DIR}/run_motion_cost.cmake)
  set_tests_properties(examples.sun360_motion_cost_quick PROPERTIES
                       LABELS smoke TIMEOUT 600 COST 60)
endif()
