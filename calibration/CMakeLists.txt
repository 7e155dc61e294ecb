# Parameters, data sets, models, objectives, optimisers, uncertainty, sensitivity, effects,
# diagnosis, run store, executors, reports. Depends on the solver, never the other way.
file(GLOB_RECURSE TILTH_CALIBRATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tilth_calibration STATIC ${TILTH_CALIBRATION_SOURCES})
target_include_directories(tilth_calibration PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tilth_calibration PUBLIC tilth_solver NLopt::nlopt Ceres::ceres fmt::fmt
                      Threads::Threads MPI::MPI_CXX)
# Distribution functions (Boost.Math) and SHA-256 (libcrypto); no public header includes them.
target_link_libraries(tilth_calibration PRIVATE Boost::headers OpenSSL::Crypto)
