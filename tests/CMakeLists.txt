find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per .cpp file, so one unfinished file never blocks another suite.
# Named <folder>_<file>, e.g. solver_test_impact.
# Tests listed here take minutes (DEM fits): they also carry the label "slow", so
# `ctest -LE slow` runs the quick suite and `ctest -L slow` only these.
set(TILTH_SLOW_TESTS apps_test_dem_twin_shear_box calibration_test_reproduce_reduced_dem
    calibration_test_diag_planted_capillary_dem calibration_test_diag_planted_rolling_dem
    calibration_test_diag_planted_tool_friction_dem calibration_test_diag_planted_null_dem
    calibration_test_diag_planted_fifth_effect_dem calibration_test_diag_designs_dem)
# Quick executables whose tests share one expensive run (a static `shared()`): one ctest entry
# each, so the run is made once rather than once per discovered test (the stand-in reproduction
# took ~7 s in each of its 12 processes).
set(TILTH_WHOLE_EXECUTABLE_TESTS calibration_test_reproduce_standin)
function(tilth_test_folder folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  foreach(src ${sources})
    get_filename_component(stem ${src} NAME_WE)
    set(name ${folder}_${stem})
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
    # tests/ itself, for the headers every folder shares (scratch_dir.hpp).
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${name} PRIVATE TILTH_SOURCE_DIR="${TILTH_SOURCE_DIR}"
                               TILTH_BINARY="$<TARGET_FILE:tilth>")
    if(name IN_LIST TILTH_SLOW_TESTS)
      # One ctest entry for the whole executable: labels are a list, which the properties of
      # gtest_discover_tests cannot carry.
      add_test(NAME ${name} COMMAND ${name})
      # 1800 s: the reduced reproduction takes ~9 min alone, and ctest -j2 runs it beside others.
      # COST: ctest -j starts the costliest first, so no long test is left to run alone at the end.
      set_tests_properties(${name} PROPERTIES TIMEOUT 1800 COST 600 LABELS "${folder};slow")
    elseif(name IN_LIST TILTH_WHOLE_EXECUTABLE_TESTS)
      add_test(NAME ${name} COMMAND ${name})
      set_tests_properties(${name} PROPERTIES TIMEOUT 900 LABELS ${folder})
    else()
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                           PROPERTIES TIMEOUT 900 LABELS ${folder})
    endif()
  endforeach()
endfunction()

tilth_test_folder(solver tilth_solver)
tilth_test_folder(calibration tilth_calibration)
# The tutorial's fifth effect (docs/effects.md): its solver part and calibration effect, the two
# files a user writes, built once for the tests that register it.
add_library(tilth_fifth_effect STATIC calibration/fifth_effect/rate_bond_strength_part.cpp
                                      calibration/fifth_effect/rate_bond_strength_effect.cpp)
target_link_libraries(tilth_fifth_effect PUBLIC tilth_calibration)
target_link_libraries(calibration_test_effects_tutorial PRIVATE tilth_fifth_effect)
target_link_libraries(calibration_test_diag_planted_fifth_effect_dem PRIVATE tilth_fifth_effect)
# App tests run the built `tilth` binary.
tilth_test_folder(apps tilth_calibration)
# Costs in core-seconds as measured (docs/measurements.md): ctest -j2 starts the reproduction, the
# longest, first, so it does not end the suite alone.
set_tests_properties(calibration_test_reproduce_reduced_dem PROPERTIES COST 900)
set_tests_properties(apps_test_dem_twin_shear_box PROPERTIES COST 250)
set_tests_properties(calibration_test_diag_planted_tool_friction_dem PROPERTIES COST 450)
set_tests_properties(calibration_test_diag_planted_rolling_dem PROPERTIES COST 110)
set_tests_properties(calibration_test_diag_planted_null_dem PROPERTIES COST 60)
set_tests_properties(calibration_test_diag_planted_capillary_dem PROPERTIES COST 110)
set_tests_properties(calibration_test_diag_planted_fifth_effect_dem PROPERTIES COST 530)
set_tests_properties(calibration_test_diag_designs_dem PROPERTIES COST 300)
file(GLOB app_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.cpp)
foreach(src ${app_tests})
  get_filename_component(stem ${src} NAME_WE)
  add_dependencies(apps_${stem} tilth)
endforeach()
# The install tree and the CMake package: installs into a temporary prefix and builds a program
# that uses find_package(tilth) (tests/install/). Needs the libraries and `tilth` built.
add_test(NAME install_find_package
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/test_find_package.sh ${CMAKE_BINARY_DIR}
                 ${CMAKE_CXX_COMPILER} ${PROJECT_VERSION})
set_tests_properties(install_find_package PROPERTIES TIMEOUT 300 LABELS install)
# Benchmarks built beside the tests, never run by ctest (docs/performance.md, "Measuring").
add_executable(bench_designs_battery bench/designs_battery/designs_battery.cpp)
target_link_libraries(bench_designs_battery PRIVATE tilth_calibration)
