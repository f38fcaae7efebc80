find_package(benchmark REQUIRED)
add_executable(bench_world bench_world.cpp)
target_link_libraries(bench_world PRIVATE saga::world benchmark::benchmark)
