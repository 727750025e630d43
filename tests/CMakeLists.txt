find_package(Catch2 REQUIRED)
include(Catch)

add_executable(swarmex_tests
  main_test.cpp
  engine/raycast_test.cpp
  engine/grid_test.cpp
  engine/png_io_test.cpp
  engine/scenario_test.cpp
  engine/physics_test.cpp
  engine/calibration_test.cpp
  engine/trial_test.cpp
  engine/determinism_test.cpp
  engine/study_test.cpp
  engine/settle_test.cpp
  engine/scale_test.cpp
  engine/golden_test.cpp
  engine/spatial_index_test.cpp
  engine/slab_pool_test.cpp
  engine/coverage_test.cpp
  engine/world_test.cpp
  engine/doorways_test.cpp
  engine/text_test.cpp
  e2e/study_cli_test.cpp
  e2e/report_cli_test.cpp
  sensors/range_sensor_test.cpp
  agents/local_map_test.cpp
  agents/tile_test.cpp
  agents/controllers_test.cpp
  comms/sharing_test.cpp
  scenarios/map_generators_test.cpp
  e2e/cli_test.cpp)
target_link_libraries(swarmex_tests PRIVATE swarmex_engine Catch2::Catch2)
target_include_directories(swarmex_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(swarmex_tests PRIVATE
  SWARMEX_BIN="$<TARGET_FILE:swarmex>"
  SWARMEX_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(swarmex_tests swarmex)
catch_discover_tests(swarmex_tests)

# the Python analysis tools (statistics against known values, reports built
# from synthetic study files), with Debian's python3
add_test(NAME python_tools
  COMMAND /usr/bin/python3 -m unittest discover -s ${CMAKE_SOURCE_DIR}/tests/tools -t ${CMAKE_SOURCE_DIR}/tests/tools)
