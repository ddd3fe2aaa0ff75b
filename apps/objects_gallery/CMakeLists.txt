# lookaround_objects_gallery: draws docs/objects_gallery.png (needs PNG writing: lookaround::stb).
if(TARGET lookaround::stb)
  add_executable(lookaround_objects_gallery objects_gallery.cpp)
  target_link_libraries(lookaround_objects_gallery PRIVATE lookaround::stb)
  lookaround_warnings(lookaround_objects_gallery)
  install(TARGETS lookaround_objects_gallery RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
