// saga.Map and saga.Camera: seeded and loaded maps, exact distances, depth images as numpy.
#include <memory>

#include "bindings.hpp"
#include "map_handle.hpp"
#include "saga/core/error.hpp"
#include "saga/core/parallel.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"
#include "saga/world/image_io.hpp"
#include "saga/world/map_io.hpp"

namespace saga::python {

namespace {

// A depth image as a numpy array that owns the image's buffer (no copy): float32 metres with
// inf where nothing is within range, or uint16 millimetres with 0 there (saga render's PNGs).
py::array depth_array(world::DepthImage&& img, bool millimetres) {
  const std::vector<py::ssize_t> shape{img.height, img.width};
  if (millimetres) {
    py::array_t<std::uint16_t> out(shape);
    std::uint16_t* p = out.mutable_data();
    for (size_t i = 0; i < img.depth.size(); ++i) p[i] = world::depth_to_millimetres(img.depth[i]);
    return std::move(out);
  }
  auto* owned = new std::vector<float>(std::move(img.depth));
  py::capsule free_when_done(owned, [](void* v) { delete static_cast<std::vector<float>*>(v); });
  return py::array_t<float>(shape, owned->data(), free_when_done);
}

bool wants_mm(const std::string& dtype) {
  if (dtype == "float32") return false;
  if (dtype == "uint16") return true;
  throw error("dtype must be 'float32' (metres, inf: no return) or 'uint16' (millimetres, 0: no return), got '", dtype, "'");
}

}  // namespace

void bind_world(py::module_& m) {
  py::class_<MapHandle, std::shared_ptr<MapHandle>>(m, "Map", "an obstacle map: a seeded generator's or a file's")
      .def_static(
          "generate",
          [](const std::string& generator, std::uint64_t seed, const py::object& config) {
            Config defaults;
            return MapHandle::exact_map(world::generate_map(generator, config_of(config, defaults), seed));
          },
          py::arg("generator") = "pillars", py::arg("seed") = 7, py::arg("config") = py::none(),
          "a seeded map (pillars, forest, pillars+rings, walls), the same as saga map --seed")
      .def_static(
          "load",
          [](const std::string& path, double voxel_m) {
            world::LoadedWorld w = world::load_world(path, voxel_m);
            auto h = std::make_shared<MapHandle>();
            h->spec = w.spec;
            h->exact = w.exact;
            h->world = std::shared_ptr<const world::World>(std::move(w.world));
            return h;
          },
          py::arg("path"), py::arg("voxel") = 0.1, "a map file: saga's YAML (exact), or a .pcd / .ply point cloud")
      .def(
          "distance",
          [](const MapHandle& h, const py::object& points) {
            const auto p = finite_doubles(points, "points");
            if (!((p.ndim() == 2 && p.shape(1) == 3) || (p.ndim() == 1 && p.shape(0) == 3)))
              throw error("points: expected an (N, 3) array or 3 numbers, got ", p.ndim(), " dimensions");
            const py::ssize_t n = p.size() / 3;
            py::array_t<double> out(n);
            const double* in = p.data();
            double* d = out.mutable_data();
            {
              py::gil_scoped_release unlocked;
              for (py::ssize_t i = 0; i < n; ++i) d[i] = h.world->distance(Vec3(in[3 * i], in[3 * i + 1], in[3 * i + 2]));
            }
            if (p.ndim() == 1) return py::object(py::float_(d[0]));
            return py::object(std::move(out));
          },
          py::arg("points"), "signed distance to the nearest obstacle (the ground included), metres; negative inside")
      .def_property_readonly("start", [](const MapHandle& h) { return to_numpy(h.spec.start); })
      .def_property_readonly("goal", [](const MapHandle& h) { return to_numpy(h.spec.goal); })
      .def_property_readonly("bounds", [](const MapHandle& h) {
        return py::make_tuple(to_numpy(h.spec.bounds.min), to_numpy(h.spec.bounds.max));
      })
      .def_property_readonly("obstacles", [](const MapHandle& h) { return h.spec.obstacles.size(); },
                             "the number of obstacles (0 for a point cloud)")
      .def_property_readonly("exact", [](const MapHandle& h) { return h.exact; })
      .def_property_readonly("seed", [](const MapHandle& h) { return h.spec.seed; })
      .def_property_readonly("generator", [](const MapHandle& h) { return h.spec.generator; })
      .def("save", [](const MapHandle& h, const std::string& path) {
        if (!h.exact) throw error("a point cloud's map has no obstacles to save; save() writes saga's YAML maps");
        world::save_map(h.spec, path);
      });

  py::class_<world::DepthCamera>(m, "Camera", "the depth camera of section `camera` (z-depth, occlusion-correct)")
      .def(py::init([](const py::object& config) {
             Config defaults;
             return world::DepthCamera(world::read_camera(config_of(config, defaults)));
           }),
           py::arg("config") = py::none())
      .def_property_readonly("width", [](const world::DepthCamera& c) { return c.config().intrinsics.width; })
      .def_property_readonly("height", [](const world::DepthCamera& c) { return c.config().intrinsics.height; })
      .def(
          "render",
          [](const world::DepthCamera& cam, const MapHandle& map, const py::object& pose, const std::string& dtype,
             int threads) -> py::object {
            const bool mm = wants_mm(dtype);
            const auto a = finite_doubles(pose, "pose");
            if (a.ndim() == 1) {
              if (a.size() < 4 || a.size() > 6)
                throw error("pose: expected (x, y, z, yaw_deg[, pitch_deg, roll_deg]) in metres and degrees, got ", a.size(),
                            " numbers");
              world::DepthImage img;
              const Pose p = pose_from(a.data(), a.size());
              {
                py::gil_scoped_release unlocked;
                img = cam.render(*map.world, p);
              }
              return depth_array(std::move(img), mm);
            }
            // A batch: (N, 4) or (N, 6) poses, rendered in parallel into one (N, H, W) array.
            if (a.ndim() != 2 || a.shape(1) < 4 || a.shape(1) > 6)
              throw error("pose: expected (x, y, z, yaw_deg[, pitch_deg, roll_deg]) or an (N, 4..6) array of them, got an array of ",
                          a.ndim(), " dimensions and ", a.size(), " numbers");
            const int n = static_cast<int>(a.shape(0)), cols = static_cast<int>(a.shape(1));
            const int w = cam.config().intrinsics.width, h = cam.config().intrinsics.height;
            std::vector<Pose> poses(static_cast<size_t>(n));
            for (int i = 0; i < n; ++i) poses[static_cast<size_t>(i)] = pose_from(a.data() + static_cast<size_t>(i) * cols, cols);
            const std::vector<py::ssize_t> shape{n, h, w};
            const size_t frame = static_cast<size_t>(w) * h;
            // One image buffer a worker, reused from pose to pose (as the C++ benchmark renders).
            const int workers = std::max(1, std::min(resolve_threads(threads), n));
            std::vector<world::DepthImage> buffers(static_cast<size_t>(workers));
            if (mm) {
              py::array_t<std::uint16_t> out(shape);
              std::uint16_t* dst = out.mutable_data();
              py::gil_scoped_release unlocked;
              parallel_for(n, workers, [&](int i, int worker) {
                world::DepthImage& img = buffers[static_cast<size_t>(worker)];
                cam.render_into(*map.world, poses[static_cast<size_t>(i)], img);
                for (size_t k = 0; k < frame; ++k) dst[static_cast<size_t>(i) * frame + k] = world::depth_to_millimetres(img.depth[k]);
              });
              return std::move(out);
            }
            py::array_t<float> out(shape);
            float* dst = out.mutable_data();
            py::gil_scoped_release unlocked;
            parallel_for(n, workers, [&](int i, int worker) {
              world::DepthImage& img = buffers[static_cast<size_t>(worker)];
              cam.render_into(*map.world, poses[static_cast<size_t>(i)], img);
              std::copy(img.depth.begin(), img.depth.end(), dst + static_cast<size_t>(i) * frame);
            });
            return std::move(out);
          },
          py::arg("map"), py::arg("pose"), py::arg("dtype") = "float32", py::arg("threads") = 1,
          "the depth image at a vehicle pose (x, y, z, yaw_deg[, pitch_deg, roll_deg]: metres in the world frame, x "
          "forward, z up, and degrees, as saga render --pose), or an (N, H, W) stack for (N, 4..6) poses rendered on "
          "`threads` cores (0 = all); float32 metres (inf where nothing is within range) or uint16 millimetres (0 there)");
}

}  // namespace saga::python
