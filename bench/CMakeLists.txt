add_executable(render_bench render_bench.cc)
target_link_libraries(render_bench PRIVATE rovio::datasets benchmark::benchmark)
