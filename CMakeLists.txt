cmake_minimum_required(VERSION 3.25)
project(lookaround VERSION 0.2.0 DESCRIPTION "Learning where to look: active observation completion"
        LANGUAGES CXX)

option(LOOKAROUND_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(LOOKAROUND_BUILD_EXAMPLES "Build the examples and command-line programs" ${PROJECT_IS_TOP_LEVEL})
option(LOOKAROUND_BUILD_BENCHMARKS "Build the benchmarks (needs Google Benchmark)" OFF)
option(LOOKAROUND_WITH_HDF5 "Build and test the HDF5 dataset adapter" OFF)
option(LOOKAROUND_WITH_OPENCV "Build and test the OpenCV adapter" OFF)
option(LOOKAROUND_WITH_MPI "Build and test the MPI adapter" OFF)
option(LOOKAROUND_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
option(LOOKAROUND_SANITIZE "Build everything with AddressSanitizer and UBSan" OFF)
option(LOOKAROUND_NATIVE "Compile our programs for this machine's CPU (-march=native)" ${PROJECT_IS_TOP_LEVEL})

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(lookaroundWarnings)

if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # Training code is unusable without optimisation; default to an optimised build.
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(LOOKAROUND_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # Lets the slowest finite-difference check probe fewer tensors under the sanitizers
  # (same code paths, ~50x slower per forward pass there).
  add_compile_definitions(LOOKAROUND_SANITIZED=1)
endif()

if(LOOKAROUND_NATIVE)
  # Our tests, examples and benchmarks run where they are built; consumers choose their own flags.
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

# The library: headers only.
add_library(lookaround INTERFACE)
add_library(lookaround::lookaround ALIAS lookaround)
target_include_directories(lookaround INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(lookaround INTERFACE cxx_std_20)
target_link_libraries(lookaround INTERFACE Eigen3::Eigen Threads::Threads)

# lookaround::version() (include/lookaround/version.hpp) is checked in, so include/ works without
# CMake: it must say this project's version.
file(READ include/lookaround/version.hpp version_hpp)
foreach(part major minor patch)
  string(REGEX MATCH "version_${part} = ([0-9]+)" _ "${version_hpp}")
  list(APPEND header_version ${CMAKE_MATCH_1})
endforeach()
list(JOIN header_version . header_version)
string(FIND "${version_hpp}" "return \"${PROJECT_VERSION}\";" at)
if(NOT header_version STREQUAL PROJECT_VERSION OR at EQUAL -1)
  message(FATAL_ERROR "include/lookaround/version.hpp says ${header_version}, project() says "
                      "${PROJECT_VERSION}: move both (and CHANGELOG.md)")
endif()

# The commit the build is made from (run.json, results.json): a header generated under the build
# tree, at configure time and again at every build (rewritten only when the commit changes).
set(LOOKAROUND_GENERATED_DIR ${PROJECT_BINARY_DIR}/generated)
set(git_commit_hpp ${LOOKAROUND_GENERATED_DIR}/lookaround/git_commit.hpp)
set(git_commit_args -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${git_commit_hpp} -P
                    ${PROJECT_SOURCE_DIR}/cmake/lookaroundGitCommit.cmake)
execute_process(COMMAND ${CMAKE_COMMAND} ${git_commit_args})
add_custom_target(lookaround_git_commit ALL COMMAND ${CMAKE_COMMAND} ${git_commit_args}
                  BYPRODUCTS ${git_commit_hpp} COMMENT "lookaround: the git commit" VERBATIM)
add_dependencies(lookaround lookaround_git_commit)
target_include_directories(lookaround INTERFACE $<BUILD_INTERFACE:${LOOKAROUND_GENERATED_DIR}>)
install(FILES ${git_commit_hpp} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lookaround)

install(TARGETS lookaround EXPORT lookaroundTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT lookaroundTargets NAMESPACE lookaround::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lookaround)
configure_package_config_file(cmake/lookaroundConfig.cmake.in
  ${PROJECT_BINARY_DIR}/lookaroundConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lookaround)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/lookaroundConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/lookaroundConfig.cmake
              ${PROJECT_BINARY_DIR}/lookaroundConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lookaround)

# Optional adapters: each its own INTERFACE target, header and option.
if(LOOKAROUND_WITH_HDF5)
  enable_language(C)  # FindHDF5 probes the C compiler
  find_package(HDF5 REQUIRED COMPONENTS C)
  add_library(lookaround_hdf5 INTERFACE)
  add_library(lookaround::hdf5 ALIAS lookaround_hdf5)
  target_link_libraries(lookaround_hdf5 INTERFACE lookaround hdf5::hdf5)
endif()

if(LOOKAROUND_WITH_OPENCV)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc)
  add_library(lookaround_opencv INTERFACE)
  add_library(lookaround::opencv ALIAS lookaround_opencv)
  target_link_libraries(lookaround_opencv INTERFACE lookaround opencv_core opencv_imgproc)
endif()

# Data-parallel training and sharded evaluation over MPI (adapters/mpi.hpp; Debian's OpenMPI:
# libopenmpi-dev, openmpi-bin). The core never includes MPI: it talks through core/communicator.hpp.
if(LOOKAROUND_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  add_library(lookaround_mpi INTERFACE)
  add_library(lookaround::mpi ALIAS lookaround_mpi)
  target_link_libraries(lookaround_mpi INTERFACE lookaround MPI::MPI_CXX)
endif()

# safetensors in and out (adapters/safetensors.hpp, model_weights.hpp) through nlohmann_json
# (Debian's nlohmann-json3-dev, header-only); ON by default when it is found.
find_package(nlohmann_json 3 QUIET)
option(LOOKAROUND_WITH_SAFETENSORS "Build and test the safetensors weights adapter" ${nlohmann_json_FOUND})
if(LOOKAROUND_WITH_SAFETENSORS)
  find_package(nlohmann_json 3 REQUIRED)
  add_library(lookaround_safetensors INTERFACE)
  add_library(lookaround::safetensors ALIAS lookaround_safetensors)
  target_link_libraries(lookaround_safetensors INTERFACE lookaround nlohmann_json::nlohmann_json)
endif()

# ONNX export of the deployed policy (lookaround_weights export-onnx -> tools/weights/
# export_onnx.py, python3-onnx) and its check by ONNX Runtime (ctest onnx.runtime: node, npm).
# No C++ dependency: the library never reads or writes ONNX itself.
option(LOOKAROUND_WITH_ONNX "lookaround_weights export-onnx and its ONNX Runtime test"
       ${LOOKAROUND_WITH_SAFETENSORS})

# The experiment's flags (adapters/cli11.hpp) through CLI11 (Debian's libcli11-dev,
# header-only); ON by default when it is found. The example programs need it.
find_package(CLI11 CONFIG QUIET)
option(LOOKAROUND_WITH_CLI11 "Build and test the CLI11 flags adapter" ${CLI11_FOUND})
if(LOOKAROUND_WITH_CLI11)
  find_package(CLI11 CONFIG REQUIRED)
  add_library(lookaround_cli11 INTERFACE)
  add_library(lookaround::cli11 ALIAS lookaround_cli11)
  target_link_libraries(lookaround_cli11 INTERFACE lookaround CLI11::CLI11)
endif()

# PNG/JPEG out (io/png.hpp) through Debian's libstb, which ships the stb implementations
# compiled: consumers include the headers and link the library, never defining
# STB_*_IMPLEMENTATION. PNG/JPEG in (io/image_decoder.hpp) through libpng and libjpeg-turbo,
# decoders maintained and fuzzed for hostile files. Not a dependency of the core target;
# programs that need images check if(TARGET lookaround::stb).
find_path(LOOKAROUND_STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb)
find_library(LOOKAROUND_STB_LIBRARY stb)
find_package(PNG)
find_package(JPEG)
if(LOOKAROUND_STB_INCLUDE_DIR AND LOOKAROUND_STB_LIBRARY AND PNG_FOUND AND JPEG_FOUND)
  add_library(lookaround_stb INTERFACE)
  add_library(lookaround::stb ALIAS lookaround_stb)
  target_include_directories(lookaround_stb SYSTEM INTERFACE ${LOOKAROUND_STB_INCLUDE_DIR})
  target_link_libraries(lookaround_stb INTERFACE lookaround ${LOOKAROUND_STB_LIBRARY} PNG::PNG
                                                 JPEG::JPEG)
else()
  message(STATUS "lookaround: libstb, libpng or libjpeg not found (libstb-dev, libpng-dev, "
                 "libjpeg62-turbo-dev): PNG/JPEG programs and tests are skipped")
endif()


# The Python module lookaround (python/: pybind11 over the same headers; Debian's pybind11-dev,
# python3-dev, python3-numpy; its tests need python3-pytest). ON by default when they are
# found. Only its own target links Python.
if(NOT DEFINED Python3_EXECUTABLE)
  # The first python3 on PATH may be one without numpy (a pyenv shim): take the first that has it.
  find_program(LOOKAROUND_PATH_PYTHON3 python3)
  foreach(candidate IN ITEMS ${LOOKAROUND_PATH_PYTHON3} /usr/bin/python3)
    if(EXISTS "${candidate}")
      execute_process(COMMAND "${candidate}" -c "import numpy" RESULT_VARIABLE no_numpy
                      OUTPUT_QUIET ERROR_QUIET)
      if(no_numpy EQUAL 0)
        set(Python3_EXECUTABLE "${candidate}" CACHE FILEPATH "Python interpreter (module, tests)")
        break()
      endif()
    endif()
  endforeach()
endif()
find_package(Python3 3.8 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
set(lookaround_python_default OFF)
if(Python3_FOUND AND pybind11_FOUND)
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import numpy" RESULT_VARIABLE no_numpy
                  OUTPUT_QUIET ERROR_QUIET)
  if(no_numpy EQUAL 0)
    set(lookaround_python_default ON)
  endif()
endif()
option(LOOKAROUND_WITH_PYTHON "Build and test the Python module (python/)" ${lookaround_python_default})
set(LOOKAROUND_PYTHON_GEOMETRIES "sun360;modelnet;sun360_16;modelnet_16" CACHE STRING
    "Geometries the Python module is built for")
option(LOOKAROUND_PYTHON_EXPERIMENTS "Python module: run_experiment (the example programs' bodies)" ON)
if(LOOKAROUND_WITH_PYTHON)
  find_package(Python3 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG REQUIRED)
  if(NOT DEFINED LOOKAROUND_PYTHON_INSTALL_DIR)
    # Relative to the prefix, where that interpreter looks (Debian: .../dist-packages).
    execute_process(COMMAND "${Python3_EXECUTABLE}" -c
      "import sysconfig as s; p = s.get_path('platlib', 'posix_prefix', {'platbase': '', 'base': ''}).lstrip('/'); print(p.replace('site-packages', 'dist-packages') if 'dist-packages' in s.get_path('purelib') else p)"
      OUTPUT_VARIABLE python_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
    set(LOOKAROUND_PYTHON_INSTALL_DIR "${python_dir}" CACHE STRING
        "Where cmake --install puts the lookaround package, relative to the prefix")
  endif()
endif()

if(LOOKAROUND_BUILD_EXAMPLES)
  add_subdirectory(apps)
  add_subdirectory(examples)
endif()
if(LOOKAROUND_WITH_PYTHON)
  add_subdirectory(python)  # after examples: run_experiment links their bodies
endif()
if(LOOKAROUND_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LOOKAROUND_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(LOOKAROUND_FUZZ)
  add_subdirectory(fuzz)
endif()
