# The examples' experiment at 16 x 16 views: a quarter of the cost, for comparing training
# recipes (the numbers the examples' defaults were chosen from).
if(TARGET lookaround::stb AND TARGET lookaround::cli11)
  add_executable(lookaround_recipe recipe.cpp)
  target_link_libraries(lookaround_recipe PRIVATE lookaround::lookaround lookaround::stb lookaround::cli11)
  lookaround_warnings(lookaround_recipe)
endif()
