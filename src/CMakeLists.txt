# One library per module; listed in dependency order, as the README's module table.
function(saga_module name)
  add_library(saga_${name} ${ARGN})
  add_library(saga::${name} ALIAS saga_${name})
  set_target_properties(saga_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME saga_${name}
    POSITION_INDEPENDENT_CODE ON)
  target_compile_features(saga_${name} PUBLIC cxx_std_17)
  target_include_directories(saga_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(saga_${name} PRIVATE -Wall -Wextra)
  set_property(GLOBAL APPEND PROPERTY SAGA_LIBRARIES saga_${name})
  install(TARGETS saga_${name} EXPORT sagaTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

saga_module(core
  core/allocator.cpp
  core/anchor_lattice.cpp
  core/bspline.cpp
  core/config.cpp
  core/decode.cpp
  core/file_io.cpp
  core/frames.cpp
  core/parallel.cpp
  core/polynomial.cpp
  core/process.cpp
  core/quintic.cpp
  core/trajectory.cpp
  core/trajectory_cost.cpp
)
target_link_libraries(saga_core PUBLIC Eigen3::Eigen yaml-cpp PRIVATE Threads::Threads)
target_compile_definitions(saga_core PRIVATE SAGA_VERSION_STRING="${PROJECT_VERSION}"
  SAGA_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
  SAGA_INSTALL_CONFIG_DIR="${CMAKE_INSTALL_FULL_DATADIR}/saga/configs")

saga_module(world
  world/camera.cpp
  world/clearance.cpp
  world/esdf.cpp
  world/generators.cpp
  world/geometric_world.cpp
  world/image_io.cpp
  world/map_io.cpp
  world/obstacles.cpp
  world/point_cloud_parts.cpp
  world/point_cloud_pcd.cpp
  world/point_cloud_ply.cpp
  world/point_cloud_world.cpp
  world/sections.cpp
  world/stereo_depth.cpp
)
target_link_libraries(saga_world PUBLIC saga_core PRIVATE nanoflann::nanoflann Threads::Threads
  opencv_core opencv_imgproc opencv_imgcodecs)

# The networks' architecture (saga/model/model_config.hpp) in every build: the ONNX planner reads
# it without LibTorch.
saga_module(model_config
  model/model_config.cpp
)
target_link_libraries(saga_model_config PUBLIC saga_core PRIVATE yaml-cpp)

if(SAGA_WITH_TORCH)
  saga_module(model
    model/backbone.cpp
    model/batch_norm.cpp
    model/conv.cpp
    model/convert.cpp
    model/inference.cpp
    model/kernels.cpp
    model/model_file.cpp
    model/networks.cpp
  )
  find_package(ZLIB REQUIRED)  # the CRC-32 of model files and checkpoints (model_file.cpp)
  target_link_libraries(saga_model PUBLIC saga_core saga_model_config ${TORCH_LIBRARIES} PRIVATE ZLIB::ZLIB)
  target_include_directories(saga_model SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
endif()

if(SAGA_WITH_TORCH)
  saga_module(train
    train/augment.cpp
    train/batch.cpp
    train/checkpoint.cpp
    train/closed_loop.cpp
    train/cost.cpp
    train/dataset.cpp
    train/depth_store.cpp
    train/sample_file.cpp
    train/distributed.cpp
    train/evaluation.cpp
    train/map_bank.cpp
    train/training_data.cpp
    train/training_maps.cpp
    train/optimizer.cpp
    train/precision.cpp
    train/rank_sums.cpp
    train/run_files.cpp
    train/scoring.cpp
    train/sections.cpp
    train/selection.cpp
    train/train_config.cpp
    train/trainer.cpp
  )
  target_link_libraries(saga_train PUBLIC saga_model saga_world PRIVATE Threads::Threads ZLIB::ZLIB)  # ZLIB: the log a park file packs
  # Data-parallel training (saga/train/distributed.hpp) on LibTorch's c10d with Gloo, where this
  # LibTorch has it (Debian's and PyTorch's do); without it --world-size and --nproc say so.
  set(saga_c10d 0)
  foreach(dir ${TORCH_INCLUDE_DIRS})
    if(EXISTS "${dir}/torch/csrc/distributed/c10d/ProcessGroupGloo.hpp" AND EXISTS "${dir}/gloo/algorithm.h")
      set(saga_c10d 1)
    endif()
  endforeach()
  if(NOT saga_c10d AND EXISTS /usr/include/gloo/algorithm.h)
    foreach(dir ${TORCH_INCLUDE_DIRS})
      if(EXISTS "${dir}/torch/csrc/distributed/c10d/ProcessGroupGloo.hpp")
        set(saga_c10d 1)
      endif()
    endforeach()
  endif()
  set_source_files_properties(train/distributed.cpp PROPERTIES COMPILE_DEFINITIONS "SAGA_HAS_C10D=${saga_c10d};USE_C10D_GLOO=1")
  message(STATUS "saga: data-parallel training on c10d/Gloo: ${saga_c10d}")
endif()

# The local map of the classical planners: occupancy fused from depth frames, its ESDF.
saga_module(mapping
  mapping/local_esdf.cpp
  mapping/occupancy_map.cpp
)
target_link_libraries(saga_mapping PUBLIC saga_world)

# The plan layer, one target per folder (docs/architecture.md): the Planner interface and the
# manoeuvres at its root; search/ beneath classical/; classical/, safety/, learned/, privileged/
# and flight/ beside each other, none including another; stack/ (the builder) above them all.
# Only learned/ needs LibTorch: a build without it has every other planner, and the builder
# makes them (cmake/SagaLayers.cmake checks the includes against these links).
saga_module(plan
  plan/lattice_answer.cpp
  plan/manoeuvres.cpp
  plan/planner.cpp
  plan/planner_spec.cpp
)
target_link_libraries(saga_plan PUBLIC saga_world)

saga_module(plan_search
  plan/search/grid_astar.cpp
  plan/search/guide_search.cpp
  plan/search/kino_astar.cpp
)
target_link_libraries(saga_plan_search PUBLIC saga_mapping)

find_library(SAGA_LBFGS_LIBRARY lbfgs REQUIRED)
find_package(NLopt REQUIRED)
saga_module(plan_classical
  plan/classical/classical_planner.cpp
  plan/classical/ego_optimizer.cpp
  plan/classical/ego_planner.cpp
  plan/classical/fast_optimizer.cpp
  plan/classical/fast_planner.cpp
  plan/classical/map_checks.cpp
  plan/classical/options.cpp
  plan/classical/replan_fsm.cpp
)
target_link_libraries(saga_plan_classical PUBLIC saga_plan saga_plan_search saga_mapping
  PRIVATE ${SAGA_LBFGS_LIBRARY} NLopt::nlopt)

saga_module(plan_safety
  plan/safety/arrival_planner.cpp
  plan/safety/depth_check.cpp
  plan/safety/depth_filter.cpp
  plan/safety/depth_frame.cpp
)
target_link_libraries(saga_plan_safety PUBLIC saga_plan)

saga_module(plan_privileged
  plan/privileged/expert_planner.cpp
  plan/privileged/oracle_scored_planner.cpp
)
target_link_libraries(saga_plan_privileged PUBLIC saga_plan)

saga_module(plan_flight
  plan/flight/flight_config.cpp
  plan/flight/pilot.cpp
  plan/flight/yaw_policy.cpp
)
target_link_libraries(saga_plan_flight PUBLIC saga_plan)

if(SAGA_WITH_TORCH)
  saga_module(learned
    plan/learned/learned_planner.cpp
  )
  target_link_libraries(saga_learned PUBLIC saga_plan saga_model)
endif()

# A network exported as ONNX (saga export), run by OpenCV's DNN module: no LibTorch.
saga_module(plan_onnx
  plan/onnx/onnx_file.cpp
  plan/onnx/onnx_planner.cpp
)
target_link_libraries(saga_plan_onnx PUBLIC saga_plan saga_model_config PRIVATE opencv_core opencv_dnn)
target_include_directories(saga_plan_onnx SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# Guidance from memory (NAME+guide): the local map, a route over it, the carrot, the escape.
saga_module(plan_guide
  plan/guide/guide_options.cpp
  plan/guide/guided_planner.cpp
  plan/guide/route_following.cpp
)
target_link_libraries(saga_plan_guide PUBLIC saga_plan saga_plan_search saga_mapping PRIVATE Threads::Threads)  # guide.fuse_beside's thread

# The flight's stack and the planner registry: each family's entries in a file of its own, the
# networks' from register_models.cpp with LibTorch, refused by name without.
saga_module(plan_stack
  plan/stack/flight_planner.cpp
  plan/stack/flight_stack.cpp
  plan/stack/planner_registry.cpp
  plan/stack/register_planners.cpp
  plan/stack/sections.cpp
)
target_link_libraries(saga_plan_stack PUBLIC saga_plan saga_plan_classical saga_plan_safety saga_plan_privileged saga_plan_onnx
  saga_plan_guide)
# Where model names are found without --models-dir (planner_registry.hpp's find_models_dir).
target_link_libraries(saga_plan_stack PRIVATE ${CMAKE_DL_LIBS})  # dladdr: the install a library runs from
target_compile_definitions(saga_plan_stack PRIVATE SAGA_SOURCE_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  SAGA_INSTALL_MODELS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/saga/models")
if(SAGA_WITH_TORCH)
  target_sources(saga_plan_stack PRIVATE plan/stack/register_models.cpp)
  target_link_libraries(saga_plan_stack PUBLIC saga_learned)
else()
  target_sources(saga_plan_stack PRIVATE plan/stack/register_models_without_torch.cpp)
endif()

saga_module(sim
  sim/episode.cpp
  sim/metrics.cpp
  sim/quadrotor.cpp
  sim/recorder.cpp
  sim/sections.cpp
  sim/sensors.cpp
  sim/simulator.cpp
  sim/vehicle.cpp
)
target_link_libraries(saga_sim PUBLIC saga_world saga_plan saga_plan_flight)

if(SAGA_WITH_TORCH)
  # Closed-loop training's flights (saga/train/closed_loop_flights.hpp): the trainer's network in
  # the simulator, apart from saga::train so that training itself needs no simulator.
  saga_module(closed_loop
    train/closed_loop_flights.cpp
  )
  target_link_libraries(saga_closed_loop PUBLIC saga_train saga_learned saga_plan_stack saga_sim)
endif()

saga_module(bench
  bench/episode_record.cpp
  bench/evaluation.cpp
  bench/figures.cpp
  bench/journal.cpp
  bench/replay.cpp
  bench/replay_page.cpp
  bench/tables.cpp
)
# The replay page's template (saga/bench/replay.hpp, docs/replay.md): web/'s three.js (pinned in
# package-lock.json, installed by npm ci into the build folder) and the page's script, bundled by
# esbuild into one HTML file that replay_page.cpp carries (.incbin). Without node and npm there is
# no page, and saga says so when asked for one.
find_program(SAGA_NODE node)
find_program(SAGA_NPM npm)
set(SAGA_WEB ${PROJECT_SOURCE_DIR}/web)
if(SAGA_NODE AND SAGA_NPM)
  set(web_build ${PROJECT_BINARY_DIR}/web)
  add_custom_command(OUTPUT ${web_build}/node_modules/.package-lock.json
    COMMAND ${CMAKE_COMMAND} -E make_directory ${web_build}
    COMMAND ${CMAKE_COMMAND} -E copy ${SAGA_WEB}/package.json ${SAGA_WEB}/package-lock.json ${web_build}
    COMMAND ${SAGA_NPM} ci --prefix ${web_build} --no-audit --no-fund --loglevel=error
    DEPENDS ${SAGA_WEB}/package.json ${SAGA_WEB}/package-lock.json
    COMMENT "npm ci: three.js and esbuild for the replay page"
    VERBATIM)
  add_custom_command(OUTPUT ${web_build}/replay.html
    COMMAND ${CMAKE_COMMAND} -E copy ${SAGA_WEB}/build.mjs ${web_build}/build.mjs
    COMMAND ${SAGA_NODE} ${web_build}/build.mjs ${web_build}/replay.html ${SAGA_WEB}
    DEPENDS ${web_build}/node_modules/.package-lock.json ${SAGA_WEB}/build.mjs ${SAGA_WEB}/src/replay.js
            ${SAGA_WEB}/src/replay.html
    COMMENT "Bundling the replay page (web/)"
    VERBATIM)
  add_custom_target(saga_replay_page DEPENDS ${web_build}/replay.html)
  add_dependencies(saga_bench saga_replay_page)
  set_source_files_properties(bench/replay_page.cpp PROPERTIES
    OBJECT_DEPENDS ${web_build}/replay.html
    COMPILE_DEFINITIONS "SAGA_REPLAY_TEMPLATE=\"${web_build}/replay.html\"")
else()
  message(STATUS "saga: node or npm not found: this build writes no replay page (scripts/install_deps.sh)")
endif()
target_link_libraries(saga_bench PUBLIC saga_sim saga_plan PRIVATE Threads::Threads nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)

# The layering, checked on every build (cmake/SagaLayers.cmake, docs/architecture.md).
include(${PROJECT_SOURCE_DIR}/cmake/SagaLayers.cmake)
saga_write_layers(${PROJECT_BINARY_DIR}/saga_layers.txt)
add_custom_target(saga_layers ALL
  COMMAND ${CMAKE_COMMAND} -DTABLE=${PROJECT_BINARY_DIR}/saga_layers.txt -DROOT=${PROJECT_SOURCE_DIR}
          -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  COMMENT "Checking the includes against the libraries' links (docs/architecture.md)"
  VERBATIM)
