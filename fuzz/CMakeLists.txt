# libFuzzer targets, one per parser (option LOOKAROUND_FUZZ; clang only): each is built with
# -fsanitize=fuzzer,address,undefined; scripts/fuzz.sh runs them over fuzz/corpus/<target>/ with
# fuzz/dict/<target>.dict. A new target: fuzz/<name>.cpp, one lookaround_fuzz_target line
# below, a seed block in make_seeds.cpp and a dictionary; scripts/fuzz.sh finds it by name.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LOOKAROUND_FUZZ needs clang (libFuzzer): CXX=clang++ cmake ...")
endif()

set(LOOKAROUND_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                          -fno-omit-frame-pointer -g)
# Assertions stay on whatever the build type: an Eigen assertion is a finding, and with NDEBUG
# the same input would pass silently as garbage (a tensor of negative size).
set(LOOKAROUND_FUZZ_COMPILE_FLAGS ${LOOKAROUND_FUZZ_FLAGS} -UNDEBUG)
add_custom_target(lookaround_fuzz)

# lookaround_fuzz_target(name [LIBS lib...]): fuzz/<name>.cpp as a libFuzzer program.
function(lookaround_fuzz_target name)
  cmake_parse_arguments(arg "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE lookaround::lookaround ${arg_LIBS})
  target_compile_options(${name} PRIVATE ${LOOKAROUND_FUZZ_COMPILE_FLAGS})
  target_link_options(${name} PRIVATE ${LOOKAROUND_FUZZ_FLAGS})
  lookaround_warnings(${name})
  add_dependencies(lookaround_fuzz ${name})
endfunction()

lookaround_fuzz_target(fuzz_off)
lookaround_fuzz_target(fuzz_native)
lookaround_fuzz_target(fuzz_checkpoint)
lookaround_fuzz_target(fuzz_one_view)
lookaround_fuzz_target(fuzz_trajectories)
if(TARGET lookaround::stb)
  lookaround_fuzz_target(fuzz_image LIBS lookaround::stb)
  # The seed writer: an ordinary program (it writes PNG and JPEG seeds too).
  add_executable(lookaround_fuzz_seeds make_seeds.cpp)
  target_link_libraries(lookaround_fuzz_seeds PRIVATE lookaround::stb)
  lookaround_warnings(lookaround_fuzz_seeds)
endif()
if(TARGET lookaround::safetensors)
  lookaround_fuzz_target(fuzz_safetensors LIBS lookaround::safetensors)
endif()
if(TARGET lookaround::hdf5)
  lookaround_fuzz_target(fuzz_hdf5 LIBS lookaround::hdf5)
endif()
