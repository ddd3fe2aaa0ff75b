# Draws docs/scenes_gallery.png: one procedural scene per category, panorama and viewgrid.
if(TARGET lookaround::stb)
  add_executable(lookaround_scenes_gallery scenes_gallery.cpp)
  target_link_libraries(lookaround_scenes_gallery PRIVATE lookaround::stb)
  lookaround_warnings(lookaround_scenes_gallery)
  install(TARGETS lookaround_scenes_gallery RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
