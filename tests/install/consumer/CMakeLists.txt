# A program outside the tilth tree that uses the installed package, as a user's would.
cmake_minimum_required(VERSION 3.25)
project(tilth_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(tilth REQUIRED)
if(DEFINED EXPECTED_VERSION AND NOT tilth_VERSION VERSION_EQUAL EXPECTED_VERSION)
  message(FATAL_ERROR "found tilth ${tilth_VERSION}, expected ${EXPECTED_VERSION}")
endif()

add_executable(tilth_consumer main.cpp)
target_link_libraries(tilth_consumer PRIVATE tilth::tilth_calibration)
