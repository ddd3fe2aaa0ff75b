# Image drawing and PNG/JPEG I/O; needs libstb (libstb-dev).
if(TARGET lookaround::stb)
  lookaround_add_test(test_io test_png.cpp LIBS lookaround::stb)
endif()
