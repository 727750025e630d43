# Benchmarks print numbers; they are never part of ctest.
add_executable(trial_throughput trial_throughput.cpp)
target_link_libraries(trial_throughput PRIVATE swarmex_engine)
target_compile_definitions(trial_throughput PRIVATE SWARMEX_BIN="$<TARGET_FILE:swarmex>")
add_dependencies(trial_throughput swarmex)

add_executable(study_throughput study_throughput.cpp)
target_link_libraries(study_throughput PRIVATE swarmex_engine)

add_executable(scaling scaling.cpp)
target_link_libraries(scaling PRIVATE swarmex_engine)

find_package(benchmark REQUIRED)
add_executable(micro micro.cpp)
target_link_libraries(micro PRIVATE swarmex_engine benchmark::benchmark)

add_executable(frontier_far frontier_far.cpp)
target_link_libraries(frontier_far PRIVATE swarmex_engine)
