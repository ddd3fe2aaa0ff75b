# Example programs: installed, each with --help.
add_executable(lookaround_env_demo env_demo.cpp)
target_link_libraries(lookaround_env_demo PRIVATE lookaround::lookaround)
lookaround_warnings(lookaround_env_demo)
install(TARGETS lookaround_env_demo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The paper's main experiment, end to end on procedural data (or a dataset file); flags through
# the CLI11 adapter (Debian's header-only libcli11-dev).
if(TARGET lookaround::stb AND TARGET lookaround::cli11)
  foreach(example sun360 modelnet)
    # The body is a library of its own (position-independent), compiled once for the program
    # and for the Python module's run_experiment (python/CMakeLists.txt).
    set(body lookaround_${example}_body)
    add_library(${body} STATIC ${example}/body.cpp)
    set_target_properties(${body} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_link_libraries(${body} PUBLIC lookaround::lookaround lookaround::stb lookaround::cli11)
    if(TARGET lookaround::safetensors)
      target_link_libraries(${body} PUBLIC lookaround::safetensors)
      target_compile_definitions(${body} PRIVATE LOOKAROUND_HAVE_SAFETENSORS)
    endif()
    if(TARGET lookaround::mpi)
      # Runs under mpirun -np K (one process without it); rank 0 writes the run folder.
      target_link_libraries(${body} PUBLIC lookaround::mpi)
      target_compile_definitions(${body} PRIVATE LOOKAROUND_HAVE_MPI)
    endif()
    if(TARGET lookaround::hdf5)
      target_link_libraries(${body} PUBLIC lookaround::hdf5)
      target_compile_definitions(${body} PRIVATE LOOKAROUND_HAVE_HDF5)
    endif()
    lookaround_warnings(${body})
    add_executable(lookaround_${example} ${example}/main.cpp)
    target_link_libraries(lookaround_${example} PRIVATE ${body})
    lookaround_warnings(lookaround_${example})
    install(TARGETS lookaround_${example} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endforeach()
else()
  message(STATUS "lookaround: examples sun360/modelnet need libstb-dev (PNG output) and "
                 "libcli11-dev (flags); skipped")
endif()
