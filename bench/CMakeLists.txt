# Google Benchmark kernels. Run: build/bench/bench_interp (prints samples per second per mode).
find_package(benchmark REQUIRED)

add_executable(bench_interp interp_bench.cpp)
target_compile_options(bench_interp PRIVATE ${GB_WARNINGS})
target_link_libraries(bench_interp PRIVATE gb_interp benchmark::benchmark benchmark::benchmark_main)
