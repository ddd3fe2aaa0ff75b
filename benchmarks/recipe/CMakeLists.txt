# The examples' experiment at 16 x 16 views: a quarter of the cost, for comparing training
# recipes (the numbers the examples' defaults were chosen from).
find_package(CLI11 CONFIG QUIET)
if(TARGET lookaround::stb AND TARGET CLI11::CLI11)
  add_executable(lookaround_recipe recipe.cpp)
  target_link_libraries(lookaround_recipe PRIVATE lookaround::lookaround lookaround::stb CLI11::CLI11)
  lookaround_warnings(lookaround_recipe)
endif()
