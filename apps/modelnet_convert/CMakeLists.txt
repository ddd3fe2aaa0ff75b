# lookaround_modelnet_convert: a ModelNet-layout folder of OFF meshes -> a native dataset file.
add_executable(lookaround_modelnet_convert modelnet_convert.cpp)
target_link_libraries(lookaround_modelnet_convert PRIVATE lookaround::lookaround)
lookaround_warnings(lookaround_modelnet_convert)
install(TARGETS lookaround_modelnet_convert RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
