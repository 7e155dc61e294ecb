# The `tilth` command line: one file per sub-command.
file(GLOB TILTH_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(tilth ${TILTH_APP_SOURCES})
target_link_libraries(tilth PRIVATE tilth_calibration CLI11::CLI11)
target_compile_definitions(tilth PRIVATE TILTH_SOURCE_DIR="${TILTH_SOURCE_DIR}")
