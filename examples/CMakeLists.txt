# Example programs: installed, each with --help.
add_executable(lookaround_env_demo env_demo.cpp)
target_link_libraries(lookaround_env_demo PRIVATE lookaround::lookaround)
lookaround_warnings(lookaround_env_demo)
install(TARGETS lookaround_env_demo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
