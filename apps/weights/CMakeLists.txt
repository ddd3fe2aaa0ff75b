# lookaround_weights (safetensors <-> checkpoints) and lookaround_inspect (a look inside any file
# the library reads). Need the safetensors adapter; lookaround_inspect reads HDF5 datasets when
# LOOKAROUND_WITH_HDF5 is ON and draws PNGs with libstb.
if(TARGET lookaround::safetensors)
  add_executable(lookaround_weights lookaround_weights.cpp)
  target_link_libraries(lookaround_weights PRIVATE lookaround::safetensors)
  # export-onnx runs tools/weights/export_onnx.py: the source tree's, else the installed copy.
  target_compile_definitions(lookaround_weights PRIVATE
    LOOKAROUND_SOURCE_TOOLS="${PROJECT_SOURCE_DIR}/tools"
    LOOKAROUND_INSTALLED_TOOLS="${CMAKE_INSTALL_FULL_DATADIR}/lookaround/tools"
    LOOKAROUND_HAVE_ONNX=$<BOOL:${LOOKAROUND_WITH_ONNX}>)
  lookaround_warnings(lookaround_weights)
  install(TARGETS lookaround_weights RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  if(LOOKAROUND_WITH_ONNX)
    install(FILES ${PROJECT_SOURCE_DIR}/tools/weights/__init__.py
                  ${PROJECT_SOURCE_DIR}/tools/weights/safetensors_io.py
                  ${PROJECT_SOURCE_DIR}/tools/weights/export_onnx.py
            DESTINATION ${CMAKE_INSTALL_DATADIR}/lookaround/tools/weights)
  endif()
endif()
if(TARGET lookaround::safetensors)
  add_executable(lookaround_inspect lookaround_inspect.cpp)
  target_link_libraries(lookaround_inspect PRIVATE lookaround::safetensors)
  if(LOOKAROUND_WITH_HDF5)
    target_link_libraries(lookaround_inspect PRIVATE lookaround::hdf5)
    target_compile_definitions(lookaround_inspect PRIVATE LOOKAROUND_HAVE_HDF5)
  endif()
  if(TARGET lookaround::stb)
    target_link_libraries(lookaround_inspect PRIVATE lookaround::stb)
    target_compile_definitions(lookaround_inspect PRIVATE LOOKAROUND_HAVE_STB)
  endif()
  lookaround_warnings(lookaround_inspect)
  install(TARGETS lookaround_inspect RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
