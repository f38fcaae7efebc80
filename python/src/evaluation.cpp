// saga.evaluate: the closed-loop benchmark of saga eval, its records as Python objects.
#include "bindings.hpp"
#include "saga/bench/evaluation.hpp"
#include "saga/core/error.hpp"
#include "saga/plan/stack/flight_planner.hpp"

namespace saga::python {

void bind_evaluation(py::module_& m) {
  py::class_<bench::EpisodeRecord>(m, "Record", "one flown episode, as saga eval records it (episodes.jsonl)")
      .def_readonly("planner", &bench::EpisodeRecord::planner)
      .def_readonly("speed", &bench::EpisodeRecord::speed)
      .def_readonly("episode", &bench::EpisodeRecord::episode)
      .def_readonly("map_seed", &bench::EpisodeRecord::map_seed)
      .def_property_readonly("outcome", [](const bench::EpisodeRecord& r) { return sim::to_string(r.outcome); })
      .def_readonly("sim_time_s", &bench::EpisodeRecord::sim_time_s)
      .def_readonly("wall_s", &bench::EpisodeRecord::wall_s)
      .def_readonly("plans", &bench::EpisodeRecord::plans)
      .def_readonly("measured_starts", &bench::EpisodeRecord::measured_starts)
      .def_readonly("dropped_frames", &bench::EpisodeRecord::dropped_frames)
      .def_readonly("stalls", &bench::EpisodeRecord::stalls)
      .def_property_readonly("time_s", [](const bench::EpisodeRecord& r) { return r.metrics.time_s; })
      .def_property_readonly("length_m", [](const bench::EpisodeRecord& r) { return r.metrics.length_m; })
      .def_property_readonly("avg_safety_m", [](const bench::EpisodeRecord& r) { return r.metrics.avg_clearance_m; })
      .def_property_readonly("min_safety_m", [](const bench::EpisodeRecord& r) { return r.metrics.min_clearance_m; })
      .def_property_readonly("smoothness", [](const bench::EpisodeRecord& r) { return r.metrics.smoothness; })
      .def_property_readonly("latency_ms", [](const bench::EpisodeRecord& r) { return r.metrics.mean_latency_ms; })
      .def_property_readonly("max_speed_mps", [](const bench::EpisodeRecord& r) { return r.metrics.max_speed_mps; })
      .def_property_readonly("path", [](const bench::EpisodeRecord& r) {
        py::array_t<double> out({static_cast<py::ssize_t>(r.path.size()), static_cast<py::ssize_t>(3)});
        for (size_t i = 0; i < r.path.size(); ++i)
          for (int k = 0; k < 3; ++k) out.mutable_data()[3 * i + k] = r.path[i](k);
        return out;
      }, "the flown positions at 5 Hz (world frame)")
      .def("to_json", &bench::to_json_line, "the record's line of episodes.jsonl")
      .def("__repr__", [](const bench::EpisodeRecord& r) {
        return "Record(" + r.planner + ", " + std::to_string(r.speed) + " m/s, episode " + std::to_string(r.episode) +
               ": " + sim::to_string(r.outcome) + ")";
      });

  m.def(
      "evaluate",
      [](const std::vector<std::string>& planners, const std::vector<double>& speeds, int episodes, std::uint64_t seed,
         const py::object& config, const std::string& models_dir, int threads) {
        Config defaults;
        const Config& c = config_of(config, defaults);
        bench::EvalConfig e;
        e.planners = planners;
        e.speeds = speeds;
        e.episodes = episodes;
        e.seed = seed;
        e.threads = threads;
        plan::FlightStackConfig stack = plan::read_flight_stack_config(c, models_dir);
        if (stack.guide.fence_inset_m >= 0) {
          const bench::EpisodeSetup setup(c);  // as saga eval: the guide keeps inside the flight region
          stack.guide.fence_to_region(sim::flight_region(setup.map(seed), setup.episode()));
        }
        const auto factory = [&stack](const std::string& name, double speed) {
          return plan::make_flight_planner(name, stack, speed);
        };
        for (const auto& n : planners) factory(n, speeds.empty() ? 0.0 : speeds.front());  // a bad name before any flight
        py::gil_scoped_release unlocked;
        return bench::run_evaluation(e, c, factory);
      },
      py::arg("planners"), py::arg("speeds") = std::vector<double>{2, 3, 4}, py::arg("episodes") = 50,
      py::arg("seed") = 1000, py::arg("config") = py::none(), py::arg("models_dir") = "", py::arg("threads") = 0,
      "saga eval's benchmark: every planner at every speed on the pillar maps of seed, seed + 1, ...; the records in "
      "saga eval's order");
  m.def("table", &bench::results_table_markdown, py::arg("records"), "saga eval's table.md of the records");
}

}  // namespace saga::python
