# Optional adapters, each tested only when its option is ON.
set(adapter_tests "")
set(adapter_libs "")
if(LOOKAROUND_WITH_HDF5)
  list(APPEND adapter_tests test_hdf5.cpp)
  list(APPEND adapter_libs lookaround::hdf5)
endif()
if(LOOKAROUND_WITH_OPENCV)
  list(APPEND adapter_tests test_opencv.cpp)
  list(APPEND adapter_libs lookaround::opencv)
endif()
if(LOOKAROUND_WITH_SAFETENSORS)
  list(APPEND adapter_tests test_safetensors.cpp test_model_weights.cpp test_old_state_dicts.cpp
    test_onnx_reference.cpp
    allocation_probe.cpp)
  list(APPEND adapter_libs lookaround::safetensors)
endif()
if(LOOKAROUND_WITH_CLI11)
  list(APPEND adapter_tests test_cli11.cpp)
  list(APPEND adapter_libs lookaround::cli11)
endif()
if(adapter_tests)
  lookaround_add_test(test_adapters ${adapter_tests} LIBS ${adapter_libs})
  if(LOOKAROUND_WITH_SAFETENSORS)
    set_source_files_properties(allocation_probe.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  endif()
  # Files a tools/ check reads with PyTorch (tools/weights/check_export.py).
  target_compile_definitions(test_adapters PRIVATE
    LOOKAROUND_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
endif()

# The Python tools beside the adapter (tools/weights), run by Debian's python3 when it has the
# modules they need: the converter's self-test needs python3-torch.
find_program(LOOKAROUND_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(LOOKAROUND_WITH_SAFETENSORS AND LOOKAROUND_PYTHON3)
  execute_process(COMMAND ${LOOKAROUND_PYTHON3} -c "import torch" RESULT_VARIABLE no_torch
                  OUTPUT_QUIET ERROR_QUIET)
  if(no_torch EQUAL 0)
    add_test(NAME tools.convert_published_selftest
             COMMAND ${LOOKAROUND_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/weights/convert_published.py
                     --selftest)
  endif()
endif()

# The ONNX export run by ONNX Runtime (tools/weights/onnx_check.sh): needs lookaround_weights,
# python3-onnx, node and npm (it installs onnxruntime-node under the build folder); skipped
# without them.
if(LOOKAROUND_WITH_ONNX AND TARGET lookaround_weights)
  add_test(NAME onnx.runtime COMMAND bash ${PROJECT_SOURCE_DIR}/tools/weights/onnx_check.sh
                                     ${CMAKE_BINARY_DIR})
  set_tests_properties(onnx.runtime PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
