# Google Benchmark kernels. Run: build/bench/bench_interp (prints samples per second per mode).
find_package(benchmark REQUIRED)

add_executable(bench_interp interp_bench.cpp)
target_compile_options(bench_interp PRIVATE ${GB_WARNINGS})
target_link_libraries(bench_interp PRIVATE gb_interp benchmark::benchmark benchmark::benchmark_main)

# Draws docs/interpolation-modes.svg from the real curves (docs/make_interpolation_plots.sh).
add_executable(interp_plot interp_plot.cpp)
target_compile_options(interp_plot PRIVATE ${GB_WARNINGS})
target_link_libraries(interp_plot PRIVATE gb_interp)

# Other rooms' kernels: bench/<room>/bench_<room>.cpp becomes bench_<room>, linked with gb_<room>
# (its own main, BENCHMARK_MAIN). Scripts in those folders run the built tools end to end.
foreach(room math io anim bake render)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${room}/bench_${room}.cpp)
    add_executable(bench_${room} ${room}/bench_${room}.cpp)
    target_compile_options(bench_${room} PRIVATE ${GB_WARNINGS})
    target_link_libraries(bench_${room} PRIVATE gb_${room} benchmark::benchmark)
  endif()
endforeach()

# Animation bytes side by side (issue 11): bake, reduction, meshopt compression and gltfpack over
# the shared assets. Run: cmake --build build --target bench_size (docs/reduction.md has figures).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_custom_target(bench_size
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/size/bench_size.py --build ${PROJECT_BINARY_DIR}
            --assets ${PROJECT_SOURCE_DIR}/../shared/assets
    DEPENDS gltf-bake gltf-bake-gen USES_TERMINAL VERBATIM)
endif()
