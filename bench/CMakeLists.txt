find_package(benchmark REQUIRED)
add_executable(bench_world bench_world.cpp)
target_link_libraries(bench_world PRIVATE saga::world benchmark::benchmark)

if(SAGA_WITH_TORCH)
  add_executable(bench_plan bench_plan.cpp)
  target_link_libraries(bench_plan PRIVATE saga::learned saga::train benchmark::benchmark)
endif()

add_executable(bench_mapping bench_mapping.cpp)
target_link_libraries(bench_mapping PRIVATE saga::mapping benchmark::benchmark)
