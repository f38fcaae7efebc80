find_package(benchmark REQUIRED)
add_executable(bench_world bench_world.cpp)
target_link_libraries(bench_world PRIVATE saga::world benchmark::benchmark)

if(SAGA_WITH_TORCH)
  add_executable(bench_plan bench_plan.cpp)
  target_link_libraries(bench_plan PRIVATE saga::plan_stack benchmark::benchmark)
  target_compile_definitions(bench_plan PRIVATE SAGA_BENCH_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
    SAGA_BENCH_CONFIG="${PROJECT_SOURCE_DIR}/configs/default.yaml")
  add_executable(bench_train bench_train.cpp)
  target_link_libraries(bench_train PRIVATE saga::train benchmark::benchmark)
  # perf/compare.sh: the C++ side of the comparison with the PyTorch twin (perf/pytorch/)
  add_executable(bench_forward bench_forward.cpp)
  target_link_libraries(bench_forward PRIVATE saga::learned)
endif()

add_executable(bench_mapping bench_mapping.cpp)
target_link_libraries(bench_mapping PRIVATE saga::mapping benchmark::benchmark)
