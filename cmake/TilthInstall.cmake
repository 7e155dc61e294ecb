# Install rules and the CMake package a program finds with find_package(tilth):
#   <prefix>/bin/tilth
#   <prefix>/include/tilth/{solver,calibration}/...      the public headers
#   <prefix>/lib/libtilth_{solver,calibration}.a
#   <prefix>/lib/cmake/tilth/tilthConfig.cmake, tilthConfigVersion.cmake, tilthTargets.cmake
# The imported targets are tilth::tilth_solver and tilth::tilth_calibration; tilthConfig.cmake finds
# their dependencies itself (find_dependency), so `find_package(tilth REQUIRED)` is all a user writes.
include(CMakePackageConfigHelpers)

set(TILTH_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/tilth")

install(TARGETS tilth_solver tilth_calibration EXPORT tilthTargets
        ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}"
        LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(TARGETS tilth RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/solver/include/" "${PROJECT_SOURCE_DIR}/calibration/include/"
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(EXPORT tilthTargets NAMESPACE tilth:: DESTINATION "${TILTH_INSTALL_CMAKEDIR}")

configure_package_config_file("${CMAKE_CURRENT_LIST_DIR}/tilthConfig.cmake.in"
                              "${PROJECT_BINARY_DIR}/tilthConfig.cmake"
                              INSTALL_DESTINATION "${TILTH_INSTALL_CMAKEDIR}")
# 0.x releases may change the interface between minor versions.
write_basic_package_version_file("${PROJECT_BINARY_DIR}/tilthConfigVersion.cmake"
                                 VERSION "${PROJECT_VERSION}" COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/tilthConfig.cmake" "${PROJECT_BINARY_DIR}/tilthConfigVersion.cmake"
        DESTINATION "${TILTH_INSTALL_CMAKEDIR}")
