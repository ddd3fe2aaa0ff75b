# The GAN refiner: its networks, loss, training and viewgrid canvas.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
lookaround_add_test(test_refine ${sources})
