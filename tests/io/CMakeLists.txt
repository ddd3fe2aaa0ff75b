# Image drawing and PNG/JPEG I/O (needs libstb, libstb-dev) and the JSON reader (core).
if(TARGET lookaround::stb)
  lookaround_add_test(test_io test_png.cpp test_json.cpp LIBS lookaround::stb)
else()
  lookaround_add_test(test_io test_json.cpp)
endif()
