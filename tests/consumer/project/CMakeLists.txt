# A downstream project as a user would write it. REQUEST: the version it asks for (default
# 0.2, this release's minor); the consumer tests also ask for incompatible ones, which must fail.
cmake_minimum_required(VERSION 3.25)
project(lookaround_consumer LANGUAGES CXX)
if(NOT DEFINED REQUEST)
  set(REQUEST 0.2)
endif()
find_package(lookaround ${REQUEST} REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lookaround::lookaround)
target_compile_options(consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_compile_definitions(consumer PRIVATE FOUND_VERSION="${lookaround_VERSION}")
