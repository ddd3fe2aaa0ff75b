# lookaround_sun360_convert: SUN360-style panorama folders -> sun360 dataset files. Needs libstb;
# writes HDF5 too when LOOKAROUND_WITH_HDF5 is ON.
if(TARGET lookaround::stb)
  add_executable(lookaround_sun360_convert sun360_convert.cpp)
  target_link_libraries(lookaround_sun360_convert PRIVATE lookaround::stb)
  if(LOOKAROUND_WITH_HDF5)
    target_link_libraries(lookaround_sun360_convert PRIVATE lookaround::hdf5)
    target_compile_definitions(lookaround_sun360_convert PRIVATE LOOKAROUND_HAVE_HDF5)
  endif()
  lookaround_warnings(lookaround_sun360_convert)
  install(TARGETS lookaround_sun360_convert RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
