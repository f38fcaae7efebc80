find_package(CLI11 REQUIRED)
add_executable(saga_cli
  main.cpp
  cli_common.cpp
  cmd_world.cpp
)
set_target_properties(saga_cli PROPERTIES OUTPUT_NAME saga)
target_link_libraries(saga_cli PRIVATE saga::world CLI11::CLI11)
target_compile_options(saga_cli PRIVATE -Wall -Wextra)
install(TARGETS saga_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
