# lookaround_weights (safetensors <-> checkpoints) and lookaround_inspect (a look inside any file
# the library reads). Need the safetensors adapter; lookaround_inspect reads HDF5 datasets when
# LOOKAROUND_WITH_HDF5 is ON and draws PNGs with libstb.
if(TARGET lookaround::safetensors)
  add_executable(lookaround_weights lookaround_weights.cpp)
  target_link_libraries(lookaround_weights PRIVATE lookaround::safetensors)
  lookaround_warnings(lookaround_weights)
  install(TARGETS lookaround_weights RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
