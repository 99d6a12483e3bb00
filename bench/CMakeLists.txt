# Google Benchmark kernels. Run: build/bench/bench_interp (prints samples per second per mode).
find_package(benchmark REQUIRED)

add_executable(bench_interp interp_bench.cpp)
target_compile_options(bench_interp PRIVATE ${GB_WARNINGS})
target_link_libraries(bench_interp PRIVATE gb_interp benchmark::benchmark benchmark::benchmark_main)

# Draws docs/interpolation-modes.svg from the real curves (docs/make_interpolation_plots.sh).
add_executable(interp_plot interp_plot.cpp)
target_compile_options(interp_plot PRIVATE ${GB_WARNINGS})
target_link_libraries(interp_plot PRIVATE gb_interp)
