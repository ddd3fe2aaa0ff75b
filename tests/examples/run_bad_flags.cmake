# Each bad flag value must stop the example at once with an error that names the flag, before
# any data is made or training starts (so nothing in the run folder is touched).
file(REMOVE_RECURSE ${OUT})
set(cases
    "--demo-start|4|--demo-start must lie in 0 to T - 1 = 3, got 4"
    "--demo-start|-1|--demo-start must lie in 0 to T - 1"
    "--demo-start|two|--demo-start needs an integer, got 'two'"
    "--demo-drop-every|0|--demo-drop-every must lie in 1 to"
    "--reward-bonus|nan|--reward-bonus must be a finite number >= 0, got 'nan'"
    "--reward-bonus|-0.01|--reward-bonus must be a finite number >= 0"
    "--reward-decay-every|0|--reward-decay-every must lie in 1 to 1000000, got 0"
    "--val-starts|-2|val_starts must lie in 0 (every start view) to"
    "--seed|-5|--seed must be >= 0, got -5"
    "--threads|999|--threads must lie in 0 (every core) to 256, got 999"
    "--threads|-1|--threads must lie in 0 (every core) to 256"
    "--forget-bias|inf|--forget-bias must be a finite number or off"
    "--reward|best|--reward must be final or reduction, got 'best'"
    "--glimpses|1|--glimpses must lie in 2 to 64, got 1"
    "--glimpses|65|--glimpses must lie in 2 to 64"
    "--eval-glimpses|3|--eval-glimpses must lie in T = 4 to 64, got 3"
    "--eval-starts|half|--eval-starts must be one of every, avg, random, centre, adversarial"
    "--advantage|best|--advantage must be critic, average, gae or monte-carlo, got 'best'"
    "--gae-lambda|0.5|--gae-lambda needs --advantage gae"
    "--seeds|0|--seeds must lie in 1 to 100, got 0"
    "--recipe|paper|--recipe must be default or published, got 'paper'"
    "--stopping|4,nan|--stopping threshold 'nan' is NaN"
    "--stopping|6,-3|--stopping threshold '-3' is"
    "--no-such-flag|1|no-such-flag")
# Each program's own data flags: the scenes' sun glow, the objects' transfer test set; neither
# program takes the other's.
if(PROGRAM MATCHES "sun360")
  list(APPEND cases "--val-starts|33|val_starts must lie in 0 (every start view) to 32 (the views"
       "--sun-glow|1.5|--sun-glow must lie in [0, 1], got 1.5"
       "--sun-glow|bright|--sun-glow needs a number, got 'bright'"
       "--sun-glow|nan|--sun-glow must be a finite number >= 0, got 'nan'"
       "--transfer-test|384|transfer-test"
       "--transfer-train|1536|transfer-train")
else()
  list(APPEND cases "--val-starts|61|val_starts must lie in 0 (every start view) to 60 (the views"
       "--sun-glow|0.5|sun-glow"
       "--transfer-test|0|--transfer-test must lie in 1 to 100000, got 0"
       "--transfer-test|many|--transfer-test needs an integer, got 'many'"
       "--transfer-train|200000|--transfer-train must lie in 1 to 100000, got 200000")
endif()
foreach(case IN LISTS cases)
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 flag)
  list(GET parts 1 value)
  list(GET parts 2 expected)
  execute_process(COMMAND ${PROGRAM} ${flag} ${value} --quick --quiet --out ${OUT}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr TIMEOUT 30)
  if(rc EQUAL 0 OR NOT rc MATCHES "^[0-9]+$")
    message(FATAL_ERROR "${flag} ${value}: expected a clean failure, got '${rc}'\n${stderr}")
  endif()
  string(FIND "${stderr}" "${expected}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${flag} ${value}: stderr lacks '${expected}':\n${stderr}")
  endif()
  if(EXISTS ${OUT})
    message(FATAL_ERROR "${flag} ${value}: the run folder was created")
  endif()
endforeach()
# --help names every sidekick setting and switch, the switches with their published names.
execute_process(COMMAND ${PROGRAM} --help RESULT_VARIABLE rc OUTPUT_VARIABLE help)
foreach(flag reward-bonus reward-decay-every demo-start demo-drop-every glimpses eval-glimpses
             eval-starts no-act-elevation no-act-time advantage gae-lambda rnd-rewards seeds
             budgets act-azimuth unknown-elevation asymmetric-critic)
  if(NOT rc EQUAL 0 OR NOT help MATCHES "--${flag} ")
    message(FATAL_ERROR "--help (exit ${rc}) does not list --${flag}:\n${help}")
  endif()
endforeach()
foreach(published "published --T" "published eval.py --T" "published --start_view"
                  "published --actOnElev False" "published --actOnTime False"
                  "published --baselineType" "published --actOnAzim True"
                  "published --knownElev False" "published --critic_full_obs True")
  string(FIND "${help}" "${published}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "--help does not name '${published}':\n${help}")
  endif()
endforeach()
