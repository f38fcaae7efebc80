find_package(CLI11 REQUIRED)
add_executable(saga_cli
  main.cpp
  cli_common.cpp
  cmd_world.cpp
)
set_target_properties(saga_cli PROPERTIES OUTPUT_NAME saga)
target_link_libraries(saga_cli PRIVATE saga::world saga::sim CLI11::CLI11 nlohmann_json::nlohmann_json)
if(SAGA_WITH_TORCH)
  target_sources(saga_cli PRIVATE cmd_learn.cpp cmd_demo.cpp cmd_eval.cpp)
  target_link_libraries(saga_cli PRIVATE saga::train saga::closed_loop saga::learned saga::sim saga::bench)
  target_compile_definitions(saga_cli PRIVATE SAGA_WITH_TORCH SAGA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
target_compile_options(saga_cli PRIVATE -Wall -Wextra)
install(TARGETS saga_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
