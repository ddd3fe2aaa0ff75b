# Runs the installed command-line programs on data the tests make.
if(TARGET lookaround_sun360_convert)
  set(libs lookaround::stb)
  if(LOOKAROUND_WITH_HDF5)
    list(APPEND libs lookaround::hdf5)
  endif()
  lookaround_add_test(test_apps test_sun360_convert.cpp LIBS ${libs})
  add_dependencies(test_apps lookaround_sun360_convert)
  target_compile_definitions(test_apps PRIVATE
    LOOKAROUND_SUN360_CONVERT="$<TARGET_FILE:lookaround_sun360_convert>"
    $<$<BOOL:${LOOKAROUND_WITH_HDF5}>:LOOKAROUND_TEST_HDF5>)
endif()
