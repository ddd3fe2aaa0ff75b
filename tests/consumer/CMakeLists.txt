# The consumer test: install the package into a temporary prefix, then configure, build and run a
# small downstream project against it with find_package(lookaround).
set(prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
set(build ${CMAKE_CURRENT_BINARY_DIR}/build)
add_test(NAME consumer.install
         COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${prefix})
add_test(NAME consumer.configure
         COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/project -B ${build}
                 -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
                 -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER})
add_test(NAME consumer.build COMMAND ${CMAKE_COMMAND} --build ${build})
add_test(NAME consumer.run COMMAND ${build}/consumer)
set_tests_properties(consumer.install PROPERTIES FIXTURES_SETUP consumer_installed)
set_tests_properties(consumer.configure PROPERTIES FIXTURES_REQUIRED consumer_installed
                     FIXTURES_SETUP consumer_configured)
set_tests_properties(consumer.build PROPERTIES FIXTURES_REQUIRED consumer_configured
                     FIXTURES_SETUP consumer_built TIMEOUT 300)
set_tests_properties(consumer.run PROPERTIES FIXTURES_REQUIRED consumer_built
                     PASS_REGULAR_EXPRESSION
                     "consumer ok \\(lookaround ${PROJECT_VERSION} at ([0-9a-f]+(-dirty)?|unknown)\\)")

# The installed lookaroundConfigVersion.cmake (SameMinorVersion): a request for another minor or
# major version, older or newer (0.1, 0.3, 1.0 against 0.2.x), must refuse to configure.
foreach(request 0.1 0.3 1.0)
  string(REPLACE "." "_" name ${request})
  add_test(NAME consumer.refuses_${name}
           COMMAND ${CMAKE_COMMAND} -DREQUEST=${request} -DVERSION=${PROJECT_VERSION}
                   -DPREFIX=${prefix} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/project
                   -DBUILD=${CMAKE_CURRENT_BINARY_DIR}/build_${name}
                   -DCXX=${CMAKE_CXX_COMPILER} -P ${CMAKE_CURRENT_SOURCE_DIR}/refuses.cmake)
  set_tests_properties(consumer.refuses_${name} PROPERTIES FIXTURES_REQUIRED consumer_installed)
endforeach()
if(TARGET lookaround_python)
  # The installed Python package imports from the prefix and steps an episode.
  list(GET LOOKAROUND_PYTHON_GEOMETRIES 0 geometry)
  add_test(NAME consumer.python
           COMMAND ${Python3_EXECUTABLE} -c "import lookaround; d = lookaround.scenes(2, 0, 0, geometry='${geometry}'); e = lookaround.LookAroundEnv(d); e.reset(seed=1); e.step(0); print('python ok')")
  set_tests_properties(consumer.python PROPERTIES FIXTURES_REQUIRED consumer_installed
    ENVIRONMENT "PYTHONPATH=${prefix}/${LOOKAROUND_PYTHON_INSTALL_DIR}"
    PASS_REGULAR_EXPRESSION "python ok")
endif()
