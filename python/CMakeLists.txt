# The Python module `lookaround` (pybind11): python/lookaround/ (the package) and its C++ half
# lookaround._core, built into <build>/python so that PYTHONPATH=<build>/python imports it.
# Only this target depends on Python; the core library does not.
set(sources src/module.cpp)
foreach(g IN LISTS LOOKAROUND_PYTHON_GEOMETRIES)
  list(APPEND sources src/bind_${g}.cpp)
endforeach()
# NO_EXTRAS: no link-time optimisation (a slow serial link) and no strip.
pybind11_add_module(lookaround_python MODULE NO_EXTRAS ${sources})
set_target_properties(lookaround_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/lookaround)
target_link_libraries(lookaround_python PRIVATE lookaround::lookaround)
foreach(g IN LISTS LOOKAROUND_PYTHON_GEOMETRIES)
  target_compile_definitions(lookaround_python PRIVATE LOOKAROUND_PYTHON_BIND_${g})
endforeach()
if(TARGET lookaround::safetensors)
  target_link_libraries(lookaround_python PRIVATE lookaround::safetensors)
  target_compile_definitions(lookaround_python PRIVATE LOOKAROUND_HAVE_SAFETENSORS)
endif()
if(TARGET lookaround::hdf5)
  target_link_libraries(lookaround_python PRIVATE lookaround::hdf5)
  target_compile_definitions(lookaround_python PRIVATE LOOKAROUND_HAVE_HDF5)
endif()
# run_experiment runs the example programs' bodies: the libraries the programs are built from
# (examples/CMakeLists.txt), so they compile once. Not with MPI: a Python host is one process.
if(LOOKAROUND_PYTHON_EXPERIMENTS AND TARGET lookaround_sun360_body AND TARGET lookaround_modelnet_body
   AND NOT TARGET lookaround::mpi)
  target_sources(lookaround_python PRIVATE src/experiment.cpp)
  target_link_libraries(lookaround_python PRIVATE lookaround_sun360_body lookaround_modelnet_body)
  target_compile_definitions(lookaround_python PRIVATE LOOKAROUND_PYTHON_EXPERIMENT)
endif()
lookaround_warnings(lookaround_python)

# The pure-Python half next to the extension, so the build folder is an importable package.
file(GLOB package_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lookaround/*.py)
foreach(f IN LISTS package_files)
  get_filename_component(n ${f} NAME)
  configure_file(${f} ${CMAKE_CURRENT_BINARY_DIR}/lookaround/${n} COPYONLY)
endforeach()

# cmake --install: into <prefix>/<LOOKAROUND_PYTHON_INSTALL_DIR>/lookaround.
install(TARGETS lookaround_python LIBRARY DESTINATION ${LOOKAROUND_PYTHON_INSTALL_DIR}/lookaround)
install(FILES ${package_files} DESTINATION ${LOOKAROUND_PYTHON_INSTALL_DIR}/lookaround)

# pytest (Debian's python3-pytest) per test file, from ctest; the C++ reference the equivalence
# tests compare with is a plain library program.
if(LOOKAROUND_BUILD_TESTS)
  enable_testing()
  add_executable(lookaround_python_reference tests/reference_episode.cpp)
  target_link_libraries(lookaround_python_reference PRIVATE lookaround::lookaround)
  if(TARGET lookaround::safetensors)
    target_link_libraries(lookaround_python_reference PRIVATE lookaround::safetensors)
    target_compile_definitions(lookaround_python_reference PRIVATE LOOKAROUND_HAVE_SAFETENSORS)
  endif()
  lookaround_warnings(lookaround_python_reference)
  set_property(GLOBAL APPEND PROPERTY LOOKAROUND_TEST_TARGETS lookaround_python
                                                             lookaround_python_reference)
  set(test_env "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}"
               "LOOKAROUND_REFERENCE=$<TARGET_FILE:lookaround_python_reference>")
  if(LOOKAROUND_SANITIZE)
    # The interpreter is not instrumented: the sanitizers' runtime must be loaded before it.
    # CPython keeps its objects at exit, so leak checking is off for these tests.
    if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
      set(asan_runtime libclang_rt.asan-x86_64.so)
    else()
      set(asan_runtime libasan.so)
    endif()
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${asan_runtime}
                    OUTPUT_VARIABLE asan_path OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND test_env "LD_PRELOAD=${asan_path}"
         "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1"
         "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
  endif()
  file(GLOB test_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(f IN LISTS test_files)
    get_filename_component(n ${f} NAME_WE)
    add_test(NAME python.${n}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_pytest.py ${f})
    set_tests_properties(python.${n} PROPERTIES
      ENVIRONMENT "${test_env}"
      SKIP_RETURN_CODE 77 TIMEOUT 900)
  endforeach()
endif()
