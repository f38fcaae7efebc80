# A program of your own that plans one frame through the flight stack (docs/architecture.md shows its
# middle; building it keeps that part compiling). Run: plan_one_frame MODELS_DIR.
add_executable(plan_one_frame plan_one_frame.cpp)
target_link_libraries(plan_one_frame PRIVATE saga::plan_stack saga::world)
target_compile_options(plan_one_frame PRIVATE -Wall -Wextra)
