# Example programs: installed, each with --help.
add_executable(lookaround_env_demo env_demo.cpp)
target_link_libraries(lookaround_env_demo PRIVATE lookaround::lookaround)
lookaround_warnings(lookaround_env_demo)
install(TARGETS lookaround_env_demo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The paper's main experiment, end to end on procedural data (or a dataset file); flags through
# the CLI11 adapter (Debian's header-only libcli11-dev).
if(TARGET lookaround::stb AND TARGET lookaround::cli11)
  foreach(example sun360 modelnet)
    add_executable(lookaround_${example} ${example}/main.cpp)
    target_link_libraries(lookaround_${example} PRIVATE lookaround::lookaround lookaround::stb lookaround::cli11)
    if(TARGET lookaround::safetensors)
      target_link_libraries(lookaround_${example} PRIVATE lookaround::safetensors)
      target_compile_definitions(lookaround_${example} PRIVATE LOOKAROUND_HAVE_SAFETENSORS)
    endif()
    if(TARGET lookaround::mpi)
      # Runs under mpirun -np K (one process without it); rank 0 writes the run folder.
      target_link_libraries(lookaround_${example} PRIVATE lookaround::mpi)
      target_compile_definitions(lookaround_${example} PRIVATE LOOKAROUND_HAVE_MPI)
    endif()
    if(TARGET lookaround::hdf5)
      target_link_libraries(lookaround_${example} PRIVATE lookaround::hdf5)
      target_compile_definitions(lookaround_${example} PRIVATE LOOKAROUND_HAVE_HDF5)
    endif()
    lookaround_warnings(lookaround_${example})
    install(TARGETS lookaround_${example} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endforeach()
else()
  message(STATUS "lookaround: examples sun360/modelnet need libstb-dev (PNG output) and "
                 "libcli11-dev (flags); skipped")
endif()
