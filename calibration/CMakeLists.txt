# Parameters, data sets, models, objectives, optimisers, uncertainty, sensitivity, effects,
# diagnosis, run store, executors, reports. Depends on the solver, never the other way.
file(GLOB_RECURSE TILTH_CALIBRATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tilth_calibration STATIC ${TILTH_CALIBRATION_SOURCES})
target_include_directories(tilth_calibration PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# cmark-gfm renders the reports' Markdown to HTML (report/markdown_html.cpp). Debian ships no CMake
# package or .pc file for its extensions, so the two libraries are found by name.
find_path(CMARK_GFM_INCLUDE_DIR cmark-gfm-core-extensions.h REQUIRED)
find_library(CMARK_GFM_LIBRARY cmark-gfm REQUIRED)
find_library(CMARK_GFM_EXTENSIONS_LIBRARY cmark-gfm-extensions REQUIRED)
target_include_directories(tilth_calibration PRIVATE ${CMARK_GFM_INCLUDE_DIR})
target_link_libraries(tilth_calibration PUBLIC tilth_solver NLopt::nlopt Ceres::ceres fmt::fmt
                      Threads::Threads MPI::MPI_CXX)
# Distribution functions (Boost.Math), SHA-256 (libcrypto) and the Markdown renderer; no public
# header includes them.
target_link_libraries(tilth_calibration PRIVATE Boost::headers OpenSSL::Crypto ${CMARK_GFM_EXTENSIONS_LIBRARY}
                      ${CMARK_GFM_LIBRARY})
