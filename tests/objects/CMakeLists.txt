# OFF reader, renderer, voxels, procedural objects, datasets and the ModelNet folder converter.
set(objects_sources test_off_reader.cpp test_renderer.cpp test_voxel_grid.cpp
    test_object_dataset.cpp test_modelnet_folder.cpp)
lookaround_add_test(test_objects ${objects_sources})
if(TARGET lookaround_modelnet_convert)
  # The installed program itself, run on a folder the test writes.
  target_compile_definitions(test_objects PRIVATE
    LOOKAROUND_MODELNET_CONVERT="$<TARGET_FILE:lookaround_modelnet_convert>")
  add_dependencies(test_objects lookaround_modelnet_convert)
  if(LOOKAROUND_WITH_HDF5)  # the program then writes .h5 outputs too
    target_link_libraries(test_objects PRIVATE lookaround::hdf5)
    target_compile_definitions(test_objects PRIVATE LOOKAROUND_TEST_HDF5)
  endif()
endif()
