# lookaround_modelnet_convert: a ModelNet-layout folder of OFF meshes -> a dataset file (native or
# HDF5 when built with it).
add_executable(lookaround_modelnet_convert modelnet_convert.cpp)
target_link_libraries(lookaround_modelnet_convert PRIVATE lookaround::lookaround)
if(LOOKAROUND_WITH_HDF5)
  target_link_libraries(lookaround_modelnet_convert PRIVATE lookaround::hdf5)
  target_compile_definitions(lookaround_modelnet_convert PRIVATE LOOKAROUND_HAVE_HDF5)
endif()
lookaround_warnings(lookaround_modelnet_convert)
install(TARGETS lookaround_modelnet_convert RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
