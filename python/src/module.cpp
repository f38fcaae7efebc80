// saga._saga: the C++ core for Python; saga/__init__.py re-exports it.
#include "bindings.hpp"

#include <cmath>

#include "saga/core/error.hpp"
#include "saga/plan/stack/sections.hpp"
#include "saga/sim/sections.hpp"
#include "saga/world/sections.hpp"

namespace saga::python {

py::array_t<double, py::array::c_style> finite_doubles(const py::handle& obj, const char* what) {
  const py::array a = py::array::ensure(obj);
  if (!a) throw py::type_error(std::string(what) + ": expected an array of numbers, got " + std::string(py::str(py::type::of(obj))));
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::type_error(std::string(what) + ": expected a float array, got dtype " + std::string(py::str(a.dtype())));
  auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  const double* p = d.data();
  for (py::ssize_t i = 0; i < d.size(); ++i)
    if (!std::isfinite(p[i])) throw error(what, ": value ", i, " is ", p[i], ", expected a finite number");
  return d;
}

Vec3 vec3(const py::handle& obj, const char* what) {
  const auto a = finite_doubles(obj, what);
  if (a.size() != 3) throw error(what, ": expected 3 numbers, got ", a.size());
  return Vec3(a.data()[0], a.data()[1], a.data()[2]);
}

double number_of(const py::handle& obj, const char* what) {
  if (!py::isinstance<py::bool_>(obj) && (py::isinstance<py::int_>(obj) || py::isinstance<py::float_>(obj))) {
    try {
      return obj.cast<double>();
    } catch (const py::cast_error&) {  // an int beyond a double's range
    }
  }
  const auto a = py::array::ensure(obj);
  if (a && a.ndim() == 0 && (a.dtype().kind() == 'f' || a.dtype().kind() == 'i' || a.dtype().kind() == 'u'))
    return py::reinterpret_borrow<py::object>(obj).attr("__float__")().cast<double>();
  throw py::type_error(std::string(what) + ": expected a number, got " + std::string(py::str(py::type::of(obj))));
}

py::array_t<double> to_numpy(const Vec3& v) {
  py::array_t<double> a(3);
  for (int i = 0; i < 3; ++i) a.mutable_data()[i] = v(i);
  return a;
}

// (x, y, z, yaw_deg[, pitch_deg, roll_deg]): metres and degrees, as saga render --pose and every
// angle of the configuration (hfov_deg, pitch_deg, ...), converted as the command line converts.
Pose pose_from(const double* r, py::ssize_t n) {
  Pose p;
  p.position = Vec3(r[0], r[1], r[2]);
  p.yaw_rad = deg2rad(r[3]);
  if (n > 4) p.pitch_rad = deg2rad(r[4]);
  if (n > 5) p.roll_rad = deg2rad(r[5]);
  return p;
}

Pose pose_of(const py::handle& obj) {
  const auto a = finite_doubles(obj, "pose");
  if (a.ndim() != 1 || a.size() < 4 || a.size() > 6)
    throw error("pose: expected (x, y, z, yaw_deg[, pitch_deg, roll_deg]) in metres and degrees, got ", a.size(), " numbers");
  return pose_from(a.data(), a.size());
}

const Config& config_of(const py::object& obj, Config& storage) {
  if (obj.is_none()) return storage;
  if (!py::isinstance<Config>(obj))
    throw py::type_error("config: expected a saga.Config or None, got " + std::string(py::str(py::type::of(obj))));
  return obj.cast<const Config&>();
}

// Every section the package's layers own, checked when a Config is made (as `saga`'s
// check_every_section does; the training sections are the command line's alone): a typo is
// refused then, not when a section is first read.
void check_sections(const Config& c) {
  world::check_world_sections(c);
  plan::check_planner_sections(c);
  sim::check_simulator_sections(c);
}

void bind_config(py::module_& m) {
  py::class_<Config>(m, "Config", "saga's configuration: the built-in defaults (configs/default.yaml), files merged "
                                  "in order, then section.key=value overrides, as the command line's --config and --set")
      .def(py::init([](const std::vector<std::string>& files, const std::vector<std::string>& overrides) {
             Config c;
             for (const auto& f : files) c.merge(Config::load(f));
             for (const auto& s : overrides) c.set(s);
             check_sections(c);
             return c;
           }),
           py::arg("files") = std::vector<std::string>{}, py::arg("set") = std::vector<std::string>{})
      .def("dump", &Config::dump, "the merged configuration as YAML");
}

}  // namespace saga::python

PYBIND11_MODULE(_saga, m) {
  namespace py = pybind11;
  m.doc() = "saga: the SAGA planner, its baselines, camera, maps, simulator and benchmark (C++ core)";
  m.attr("__version__") = saga::version();
  // Every saga::Error is a saga.Error (a ValueError) with the same message.
  static py::exception<saga::Error> error_type(m, "Error", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const saga::Error& e) {
      error_type(e.what());
    }
  });
  saga::python::bind_config(m);
  saga::python::bind_world(m);
  saga::python::bind_planning(m);
  saga::python::bind_evaluation(m);
  saga::python::bind_flight_env(m);
}
