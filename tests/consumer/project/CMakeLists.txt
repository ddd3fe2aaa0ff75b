# A downstream project as a user would write it.
cmake_minimum_required(VERSION 3.25)
project(lookaround_consumer LANGUAGES CXX)
find_package(lookaround 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lookaround::lookaround)
target_compile_options(consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)
