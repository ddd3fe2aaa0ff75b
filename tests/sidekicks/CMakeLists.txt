# Sidekicks: hand-made score and coverage tables, the one-view tables and their cache, training
# with each sidekick; the Fig. S1 pictures need libstb (lookaround::stb) to write PNGs.
set(sources test_view_scores.cpp test_coverage.cpp test_one_view_tables.cpp
            test_sidekick_training.cpp)
if(TARGET lookaround::stb)
  lookaround_add_test(test_sidekicks ${sources} test_sidekick_pictures.cpp LIBS lookaround::stb)
else()
  lookaround_add_test(test_sidekicks ${sources})
endif()
