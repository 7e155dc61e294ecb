# The DEM engine. It must never include a calibration header.
file(GLOB_RECURSE TILTH_SOLVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tilth_solver STATIC ${TILTH_SOLVER_SOURCES})
target_include_directories(tilth_solver PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tilth_solver PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json
                      ${HDF5_C_LIBRARIES})
target_link_libraries(tilth_solver PRIVATE Boost::headers)  # Student's t quantile (Boost.Math, header-only)
target_include_directories(tilth_solver PUBLIC ${HDF5_C_INCLUDE_DIRS})
# The project version, for the sources of this build only (an installed header never reads it;
# tilth::solver::version() gives it to a program that links the library).
target_compile_definitions(tilth_solver PUBLIC $<BUILD_INTERFACE:TILTH_VERSION="${PROJECT_VERSION}">)
# The force kernels never read errno or floating-point exception flags: without -fmath-errno every
# std::sqrt is the bare instruction, not an instruction plus a test and a library call for negative
# input (~10% of the cohesionless soil-bin step), and -fno-trapping-math lets the compiler turn
# short branches into selects (~2%). Each operation still rounds as IEEE says, so results stay
# bit-identical (checked against the previous build on the soil-bin benchmarks).
set_source_files_properties(src/pair_forces.cpp src/wall_forces.cpp src/bond/bond.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
