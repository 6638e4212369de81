# SPDX-License-Identifier: MIT
# Benchmarks: built with the tree, run by `make bench` (scripts/bench.sh), never by
# ctest — speed and accuracy figures are measured, not asserted.
find_package(benchmark REQUIRED)

add_executable(bench_accuracy_mc accuracy_mc.cpp)
target_link_libraries(bench_accuracy_mc PRIVATE tilt)

add_executable(bench_service_life_mc service_life_mc.cpp)
target_link_libraries(bench_service_life_mc PRIVATE tilt)

add_executable(bench_pipeline pipeline_bench.cpp)
target_link_libraries(bench_pipeline PRIVATE tilt benchmark::benchmark)

add_executable(bench_pipeline_instructions pipeline_instructions.cpp)
target_link_libraries(bench_pipeline_instructions PRIVATE tilt)
