cmake_minimum_required(VERSION 3.25)
project(swarmex VERSION 0.3.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Determinism is part of the contract: no fast-math and no fused multiply-add
# contraction, so a trial computes the same bits on every build of a version.
add_compile_options(-Wall -Wextra -ffp-contract=off -fno-fast-math)

option(SWARMEX_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
if(SWARMEX_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(spdlog REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)

# the force sums and the sensor's body bearings vectorise only without
# errno and trapping maths, which change no value
set_source_files_properties(agents/controllers.cpp sensors/range_sensor.cpp
                            PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")

# core: grid, raycast, random streams, scenario spec, spatial index
add_library(swarmex_core STATIC
  engine/grid.cpp
  engine/scenario.cpp
  engine/spatial_index.cpp
  engine/doorways.cpp
  engine/png_io.cpp
  scenarios/generators/map_generators.cpp)
target_include_directories(swarmex_core PUBLIC ${CMAKE_SOURCE_DIR} ${RANDOM123_INCLUDE_DIR})
target_link_libraries(swarmex_core PUBLIC tomlplusplus::tomlplusplus PkgConfig::SPNG Eigen3::Eigen TBB::tbb)
target_compile_definitions(swarmex_core PUBLIC SWARMEX_VERSION="${PROJECT_VERSION}")

add_library(swarmex_sensors STATIC sensors/range_sensor.cpp)
target_link_libraries(swarmex_sensors PUBLIC swarmex_core)

add_library(swarmex_agents STATIC agents/local_map.cpp agents/controllers.cpp)
target_link_libraries(swarmex_agents PUBLIC swarmex_core)

add_library(swarmex_comms STATIC comms/sharing.cpp)
target_link_libraries(swarmex_comms PUBLIC swarmex_agents PRIVATE PkgConfig::XXHASH)

# engine: the trial runner, metrics, digest and HDF5 / PNG output
add_library(swarmex_engine STATIC
  engine/world.cpp
  engine/study.cpp
  engine/study_plan.cpp
  engine/journal.cpp
  engine/study_file.cpp
  engine/study_runner.cpp
  engine/physics.cpp
  engine/trial.cpp
  engine/calibration.cpp
  engine/h5.cpp
  engine/hdf5_io.cpp
  engine/render.cpp)
target_link_libraries(swarmex_engine PUBLIC
  swarmex_sensors swarmex_agents swarmex_comms TBB::tbb hdf5::hdf5 PkgConfig::XXHASH)

add_executable(swarmex
  engine/cli/main.cpp
  engine/cli/run_command.cpp
  engine/cli/info_command.cpp
  engine/cli/map_command.cpp
  engine/cli/study_command.cpp
  engine/cli/replay_command.cpp
  engine/cli/report_command.cpp
  engine/cli/trial_output.cpp)
target_link_libraries(swarmex PRIVATE swarmex_engine CLI11::CLI11 spdlog::spdlog)
set_target_properties(swarmex PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_compile_definitions(swarmex PRIVATE SWARMEX_TOOLS_DIR="${CMAKE_SOURCE_DIR}/tools")

option(SWARMEX_BUILD_TESTS "Build the Catch2 test suite" ON)
if(SWARMEX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

option(SWARMEX_BUILD_BENCH "Build the benchmarks in bench/" ON)
if(SWARMEX_BUILD_BENCH)
  add_subdirectory(bench)
endif()
