find_package(CLI11 REQUIRED)
# demo, map, render and eval in every build (eval and demo fly the classical planners and the
# expert without LibTorch); dataset, train, score and plan with it.
add_executable(saga_cli
  main.cpp
  cli_common.cpp
  cmd_demo.cpp
  cmd_eval.cpp
  cmd_plan.cpp
  cmd_world.cpp
)
set_target_properties(saga_cli PROPERTIES OUTPUT_NAME saga)
target_link_libraries(saga_cli PRIVATE saga::world saga::sim saga::plan_stack saga::plan_onnx saga::bench CLI11::CLI11 nlohmann_json::nlohmann_json)
if(SAGA_WITH_TORCH)
  target_sources(saga_cli PRIVATE cmd_export.cpp cmd_learn.cpp cmd_select.cpp rank_launcher.cpp)
  target_link_libraries(saga_cli PRIVATE saga::train saga::closed_loop)
  target_compile_definitions(saga_cli PRIVATE SAGA_WITH_TORCH SAGA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
target_compile_options(saga_cli PRIVATE -Wall -Wextra)
install(TARGETS saga_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(SAGA_WITH_TORCH)
  # saga export's exporter and the network it loads, the pure-Python modules of saga's Python
  # package: into the build's package folder (also where no extension is built, as under the
  # sanitizers) and into PREFIX/share/saga/python/saga, where an installed saga finds them
  # (python/CMakeLists.txt installs them into the package too).
  foreach(module torch.py onnx_export.py)
    configure_file(${PROJECT_SOURCE_DIR}/python/saga/${module} ${PROJECT_BINARY_DIR}/python/saga/${module} COPYONLY)
    install(FILES ${PROJECT_SOURCE_DIR}/python/saga/${module} DESTINATION ${CMAKE_INSTALL_DATADIR}/saga/python/saga)
  endforeach()
endif()
