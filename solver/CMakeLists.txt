# The DEM engine. It must never include a calibration header.
file(GLOB_RECURSE TILTH_SOLVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tilth_solver STATIC ${TILTH_SOLVER_SOURCES})
target_include_directories(tilth_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tilth_solver PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json
                      ${HDF5_C_LIBRARIES})
target_include_directories(tilth_solver PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(tilth_solver PUBLIC TILTH_VERSION="${PROJECT_VERSION}")
