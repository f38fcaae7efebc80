#pragma once
// The Python extension `saga._saga` (pybind11): one binder per part, the shared conversions.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "saga/core/config.hpp"
#include "saga/core/types.hpp"

namespace saga::python {

namespace py = pybind11;

void bind_config(py::module_& m);
void bind_world(py::module_& m);
void bind_planning(py::module_& m);
void bind_evaluation(py::module_& m);
void bind_flight_env(py::module_& m);

// A float array of `what`, refused by name unless its dtype is a floating type and every value
// finite (NaN and inf have no meaning in a position, a state or a goal).
py::array_t<double, py::array::c_style> finite_doubles(const py::handle& obj, const char* what);
// Three finite numbers.
Vec3 vec3(const py::handle& obj, const char* what);
// One number (a Python int or float, or a 0-d numeric array); a TypeError naming `what` otherwise.
double number_of(const py::handle& obj, const char* what);
py::array_t<double> to_numpy(const Vec3& v);
// A pose from (x, y, z, yaw[, pitch, roll]), metres and radians: from Python, or from the n
// (4 to 6) finite numbers at r.
Pose pose_of(const py::handle& obj);
Pose pose_from(const double* r, py::ssize_t n);

// The configuration a Python caller gives: a saga.Config, or None for the built-in defaults.
const Config& config_of(const py::object& obj, Config& storage);

}  // namespace saga::python
