find_package(GTest REQUIRED)
include(GoogleTest)
# tests/support: helpers shared by the suites
include_directories(${CMAKE_CURRENT_SOURCE_DIR})

function(saga_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE saga::world GTest::gtest GTest::gtest_main opencv_imgcodecs)
  target_include_directories(${name} PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(${name} PRIVATE SAGA_TEST_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

saga_test(test_core core/test_quintic.cpp core/test_lattice.cpp core/test_config.cpp core/test_frames.cpp
  core/test_trajectory_cost.cpp core/test_allocator.cpp core/test_file_io.cpp core/test_parallel.cpp core/test_bspline.cpp
  core/test_process.cpp)
saga_test(test_world world/test_obstacles.cpp world/test_geometric_world.cpp world/test_generators.cpp
  world/test_map_io.cpp world/test_point_cloud.cpp world/test_esdf.cpp world/test_camera.cpp world/test_stereo_depth.cpp
  world/test_clearance.cpp)

if(SAGA_BUILD_APPS)
  add_test(NAME cli_smoke COMMAND ${CMAKE_COMMAND} -DSAGA=$<TARGET_FILE:saga_cli> -DWITH_TORCH=${SAGA_WITH_TORCH}
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_work -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.cmake)
endif()

# Nothing in the repository points outside it, and the licence is there (tests/repo/).
add_test(NAME repository_self_contained COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repo/self_contained.sh ${PROJECT_SOURCE_DIR})
# No call draws two random numbers as its arguments (their order would depend on the compiler).
add_test(NAME sequenced_draws COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/repo/sequenced_draws.py ${PROJECT_SOURCE_DIR})
# The C++ of docs/architecture.md is examples/cpp/plan_one_frame.cpp's middle, and that program plans a frame.
if(SAGA_WITH_TORCH AND SAGA_BUILD_APPS)
  add_test(NAME docs_snippet COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repo/docs_snippet.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE:plan_one_frame>)
else()
  add_test(NAME docs_snippet COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repo/docs_snippet.sh ${PROJECT_SOURCE_DIR})
endif()
# docs/architecture.md's graph is CMake's link graph (the full build: LibTorch and the apps).
if(SAGA_WITH_TORCH AND SAGA_BUILD_APPS)
  add_test(NAME architecture_graph COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repo/architecture_graph.sh ${PROJECT_SOURCE_DIR}
    ${CMAKE_CURRENT_BINARY_DIR}/architecture_graph_work)
endif()
# The layering check itself (cmake/check_layers.cmake, run by every build) on a made-up tree.
add_test(NAME layers_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repo/layers_check.sh ${PROJECT_SOURCE_DIR}
  ${CMAKE_CURRENT_BINARY_DIR}/layers_check_work)

# find_package(saga) from another CMake project, against an install of this build.
add_test(NAME consumer_find_package COMMAND ${CMAKE_COMMAND}
  -DSAGA_BUILD=${PROJECT_BINARY_DIR} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
  -DMODELS=${PROJECT_SOURCE_DIR}/models -DWITH_TORCH=${SAGA_WITH_TORCH}
  -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer_work -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)

if(SAGA_WITH_TORCH)
  add_executable(test_model model/test_networks.cpp model/test_inference.cpp)
  target_link_libraries(test_model PRIVATE saga::model saga::world GTest::gtest GTest::gtest_main)
  # test_inference.cpp: the private kernel header, and the shipped models
  target_include_directories(test_model PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(test_model PRIVATE SAGA_TEST_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  # The C++ networks against the PyTorch twin (perf/pytorch/), for every shipped model.
  add_executable(twin_dump model/twin_dump.cpp)
  target_link_libraries(twin_dump PRIVATE saga::model saga::world)
  add_test(NAME twin_agreement COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/model/twin_agreement.sh $<TARGET_FILE:twin_dump>
    ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/twin_work)
  set_tests_properties(twin_agreement PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
  gtest_discover_tests(test_model DISCOVERY_TIMEOUT 120)
endif()

if(SAGA_WITH_TORCH)
  add_executable(test_train train/test_cost.cpp train/test_score_loss.cpp train/test_dataset.cpp train/test_trainer.cpp train/test_config_train.cpp
    train/test_precision.cpp train/test_selection.cpp
    train/test_map_bank.cpp train/test_optimizer.cpp train/test_closed_loop.cpp)
  # saga::closed_loop for test_closed_loop.cpp's flights (it brings saga::train)
  target_link_libraries(test_train PRIVATE saga::closed_loop GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_train PRIVATE SAGA_TEST_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
  gtest_discover_tests(test_train DISCOVERY_TIMEOUT 120)
  # Data-parallel parts against one process (its ranks: child processes of itself on 127.0.0.1).
  add_executable(test_distributed train/test_distributed.cpp)
  target_link_libraries(test_distributed PRIVATE saga::train GTest::gtest)
  gtest_discover_tests(test_distributed DISCOVERY_TIMEOUT 120)
  # One training step against the PyTorch twin of the network and the cost (perf/pytorch/).
  add_executable(train_step_dump train/train_step_dump.cpp)
  target_link_libraries(train_step_dump PRIVATE saga::train saga::world)
  add_test(NAME train_twin_agreement COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/train/train_twin_agreement.sh
    $<TARGET_FILE:train_step_dump> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/train_twin_work)
  set_tests_properties(train_twin_agreement PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
  add_executable(test_learned plan/test_learned_planner.cpp plan/test_plan_from_flights.cpp)
  target_link_libraries(test_learned PRIVATE saga::learned saga::plan_stack saga::sim GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_learned PRIVATE SAGA_TEST_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
    SAGA_TEST_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  gtest_discover_tests(test_learned DISCOVERY_TIMEOUT 120)
endif()

if(SAGA_WITH_TORCH AND SAGA_BUILD_APPS)
  add_test(NAME cli_learn COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/learn_test.sh $<TARGET_FILE:saga_cli>
    ${CMAKE_CURRENT_BINARY_DIR}/learn_work)
  add_test(NAME cli_distributed COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/distributed_test.sh $<TARGET_FILE:saga_cli>
    ${CMAKE_CURRENT_BINARY_DIR}/distributed_work)
  set_tests_properties(cli_distributed PROPERTIES TIMEOUT 300)
  add_test(NAME cli_export COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/export_test.sh $<TARGET_FILE:saga_cli>
    ${PROJECT_SOURCE_DIR}/models ${CMAKE_CURRENT_BINARY_DIR}/export_work)
  set_tests_properties(cli_export PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
  add_test(NAME cli_hostile COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/hostile_test.sh $<TARGET_FILE:saga_cli>
    ${PROJECT_SOURCE_DIR}/models ${CMAKE_CURRENT_BINARY_DIR}/hostile_work)
endif()

# The README's commands as a newcomer runs them, from a folder outside the repository, against the
# build tree and against an install of this build (newcomer_test.sh).
add_test(NAME cli_newcomer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/newcomer_test.sh ${PROJECT_BINARY_DIR}
  ${CMAKE_CURRENT_BINARY_DIR}/newcomer_work $<IF:$<BOOL:${SAGA_WITH_TORCH}>,ON,OFF>)
set_tests_properties(cli_newcomer PROPERTIES TIMEOUT 900)

add_executable(test_plan plan/test_expert.cpp plan/test_arrival.cpp plan/test_depth_frame.cpp plan/test_manoeuvres.cpp
  plan/test_depth_check.cpp plan/test_flight_stack.cpp plan/test_yaw_policy.cpp plan/test_pilot.cpp
  plan/test_ego_planner.cpp plan/test_fast_planner.cpp plan/test_replan_fsm.cpp plan/test_onnx_file.cpp
  plan/test_guide_search.cpp plan/test_guided_planner.cpp plan/test_guide_escape.cpp plan/test_flight_config.cpp)
target_link_libraries(test_plan PRIVATE saga::plan_stack saga::plan_flight GTest::gtest GTest::gtest_main)
target_compile_definitions(test_plan PRIVATE SAGA_TEST_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
  SAGA_TEST_FUZZ_CORPUS_DIR="${PROJECT_SOURCE_DIR}/fuzz/corpus")
gtest_discover_tests(test_plan DISCOVERY_TIMEOUT 60)

add_executable(test_sim sim/test_quadrotor.cpp sim/test_vehicle.cpp sim/test_episode.cpp sim/test_episode_config.cpp sim/test_classical_flight.cpp sim/test_recorder.cpp sim/test_sensors.cpp)
target_link_libraries(test_sim PRIVATE saga::sim saga::plan_stack GTest::gtest GTest::gtest_main)
target_compile_definitions(test_sim PRIVATE SAGA_TEST_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
gtest_discover_tests(test_sim DISCOVERY_TIMEOUT 60)

# The replay page in headless Chromium (exit 77 = skipped: no Chromium, or no node and npm).
add_executable(image_diff support/image_diff.cpp)
target_link_libraries(image_diff PRIVATE opencv_core opencv_imgcodecs)
target_include_directories(image_diff PRIVATE ${OpenCV_INCLUDE_DIRS})
if(SAGA_BUILD_APPS)
  add_test(NAME replay_browser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/replay_browser_test.sh $<TARGET_FILE:saga_cli>
    $<TARGET_FILE:image_diff> ${CMAKE_CURRENT_SOURCE_DIR}/data/replay_ego_seed7.png ${CMAKE_CURRENT_BINARY_DIR}/replay_work)
  set_tests_properties(replay_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
add_executable(test_bench bench/test_evaluation.cpp bench/test_replay.cpp)
target_link_libraries(test_bench PRIVATE saga::bench GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs)
target_include_directories(test_bench PRIVATE ${OpenCV_INCLUDE_DIRS})
gtest_discover_tests(test_bench DISCOVERY_TIMEOUT 60)

add_executable(test_mapping mapping/test_occupancy_map.cpp mapping/test_local_esdf.cpp)
target_link_libraries(test_mapping PRIVATE saga::mapping GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_mapping DISCOVERY_TIMEOUT 60)
