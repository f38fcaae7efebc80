# The Python package `saga` (pybind11, Debian's pybind11-dev): the extension saga._saga and
# saga/__init__.py, importable from build/python (PYTHONPATH) and installed into the
# interpreter's dist-packages by cmake --install.
# Debian's interpreter (the one python3-numpy is for) unless told otherwise, found the modern way
# (LibTorch's CMake leaves a PYTHON_EXECUTABLE behind that the old way would take).
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module REQUIRED)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(saga_python MODULE src/module.cpp src/world.cpp src/planning.cpp src/evaluation.cpp src/flight_env.cpp)
set_target_properties(saga_python PROPERTIES OUTPUT_NAME _saga LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/saga)
target_link_libraries(saga_python PRIVATE saga::plan_stack saga::bench saga::sim saga::world)
target_compile_options(saga_python PRIVATE -Wall -Wextra)
configure_file(saga/__init__.py ${PROJECT_BINARY_DIR}/python/saga/__init__.py COPYONLY)

set(SAGA_PYTHON_DIR "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages/saga"
    CACHE PATH "where cmake --install puts the Python package (relative to the prefix)")
install(TARGETS saga_python LIBRARY DESTINATION ${SAGA_PYTHON_DIR})
install(FILES saga/__init__.py saga/torch.py saga/onnx_export.py DESTINATION ${SAGA_PYTHON_DIR})

if(SAGA_BUILD_TESTS)
  # The Python results against the command line's, bit for bit, and bad input refused by name.
  add_test(NAME python_package COMMAND ${Python3_EXECUTABLE} -m unittest discover -v -s ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_package PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SAGA_CLI=$<TARGET_FILE:saga_cli>;SAGA_MODELS=${PROJECT_SOURCE_DIR}/models;SAGA_WORK=${CMAKE_CURRENT_BINARY_DIR}/test_work;SAGA_WITH_TORCH=${SAGA_WITH_TORCH}")
  if(SAGA_WITH_TORCH)
    # The README's example keeps working (two maps; the README's five take about half a minute).
    add_test(NAME python_example COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/own_score.py
      --models ${PROJECT_SOURCE_DIR}/models --maps 2)
    set_tests_properties(python_example PROPERTIES TIMEOUT 300 ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python"
      PASS_REGULAR_EXPRESSION "success at 4 m/s on 2 maps: my rule [0-9]+%, SAGA [0-9]+%")
  endif()
endif()
