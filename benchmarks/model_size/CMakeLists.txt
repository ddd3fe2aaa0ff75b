# Parameters and forward multiply-adds per glimpse of the 2019 model and the masked completion
# model, on the SUN360 and ModelNet geometries (counted, not timed).
add_executable(lookaround_model_size model_size.cpp)
target_link_libraries(lookaround_model_size PRIVATE lookaround::lookaround)
lookaround_warnings(lookaround_model_size)
