# Google Benchmark targets. Not part of ctest: run them by hand or through
# scripts/bench_vs_numpy.py (see README, "Benchmarks").
find_package(benchmark REQUIRED)
add_executable(kernel_benchmark kernel_benchmark.cpp)
target_link_libraries(kernel_benchmark PRIVATE jointkin benchmark::benchmark jointkin_warnings)
target_compile_definitions(kernel_benchmark PRIVATE JOINTKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
