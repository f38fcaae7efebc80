# A separate project that uses an installed saga through find_package.
cmake_minimum_required(VERSION 3.16)
project(saga_consumer LANGUAGES CXX)
find_package(saga 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE saga::world)
# examples/cpp/plan_one_frame.cpp, whose middle is the C++ of docs/architecture.md ("From C++"), where saga
# was built with LibTorch (saga::learned, which saga::plan_stack then links).
if(TARGET saga::learned AND TARGET saga::plan_stack)
  add_executable(consumer_planner ${CMAKE_CURRENT_SOURCE_DIR}/../../examples/cpp/plan_one_frame.cpp)
  target_link_libraries(consumer_planner PRIVATE saga::plan_stack)
endif()
