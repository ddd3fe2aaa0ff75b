# Runs the installed command-line programs on data the tests make.
set(app_tests "")
set(app_libs "")
set(app_defs "")
set(app_programs "")
if(TARGET lookaround_sun360_convert)
  list(APPEND app_tests test_sun360_convert.cpp)
  list(APPEND app_libs lookaround::stb)
  if(LOOKAROUND_WITH_HDF5)
    list(APPEND app_libs lookaround::hdf5)
  endif()
  list(APPEND app_programs lookaround_sun360_convert)
  list(APPEND app_defs LOOKAROUND_SUN360_CONVERT="$<TARGET_FILE:lookaround_sun360_convert>"
       $<$<BOOL:${LOOKAROUND_WITH_HDF5}>:LOOKAROUND_TEST_HDF5>)
endif()
if(TARGET lookaround_weights)
  list(APPEND app_tests test_weights_programs.cpp)
  list(APPEND app_libs lookaround::safetensors)
  list(APPEND app_programs lookaround_weights lookaround_inspect)
  list(APPEND app_defs LOOKAROUND_WEIGHTS="$<TARGET_FILE:lookaround_weights>"
       LOOKAROUND_INSPECT="$<TARGET_FILE:lookaround_inspect>"
       $<$<BOOL:${LOOKAROUND_WITH_HDF5}>:LOOKAROUND_TEST_HDF5>
       $<$<TARGET_EXISTS:lookaround::stb>:LOOKAROUND_TEST_PNG>)
endif()
if(app_tests)
  lookaround_add_test(test_apps ${app_tests} LIBS ${app_libs})
  add_dependencies(test_apps ${app_programs})
  target_compile_definitions(test_apps PRIVATE ${app_defs})
endif()
