// _planemap: the private extension under the planemap Python package (python/planemap/).
// The Python layer adds the typed API, dataclasses and docstrings; this module converts and calls.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <chrono>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "convert.hpp"
#include "planemap/city_map.hpp"
#include "planemap/error.hpp"
#include "planemap/ground_segmentation.hpp"
#include "planemap/io.hpp"
#include "planemap/mean_shift.hpp"
#include "planemap/navigable_space.hpp"
#include "planemap/odometry.hpp"
#include "planemap/planar_region_pipeline.hpp"
#include "planemap/plane_extraction.hpp"
#include "planemap/simulate.hpp"
#include "settings.hpp"

namespace py = pybind11;
using namespace planemap;          // NOLINT(google-build-using-namespace): binding code
using namespace planemap::python;  // NOLINT(google-build-using-namespace)

namespace {

// A read-only numpy view of a cloud's data; it keeps the Python cloud object alive.
py::array read_only(py::array view) {
  view.attr("flags").attr("writeable") = false;
  return view;
}

template <typename T>
py::object optional_view(std::vector<T>& values, const py::object& owner) {
  if (values.empty()) return py::none();
  return read_only(py::array_t<T>({static_cast<py::ssize_t>(values.size())}, {static_cast<py::ssize_t>(sizeof(T))},
                                  values.data(), owner));
}

// Points of a cloud in world coordinates (origin added), float64 (N, 3).
py::array_t<double> world_points(const PointCloud& cloud) {
  py::array_t<double> out({static_cast<py::ssize_t>(cloud.size()), py::ssize_t{3}});
  auto m = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.world_point(i);
    for (int j = 0; j < 3; ++j) m(static_cast<py::ssize_t>(i), j) = p[j];
  }
  return out;
}

// The cloud to process: a Cloud object as it is (not copied), or an array converted; a sensor pose
// given in the points' coordinates replaces the cloud's (stored relative to the origin, like the points).
class CloudArgument {
 public:
  CloudArgument(const py::object& points, const py::object& sensor_pose, NanPolicy nan) {
    if (py::isinstance<PointCloud>(points)) {
      cloud_ = &points.cast<const PointCloud&>();
    } else {
      const auto array = py::array::ensure(points);
      if (!array) throw py::value_error("points: expected an (N, 3) numpy array or a planemap Cloud");
      owned_ = cloud_from_array(array, nan);
      cloud_ = &owned_;
    }
    if (!sensor_pose.is_none()) {
      Eigen::Isometry3d pose = pose_from_object(sensor_pose, "sensor_pose");
      if (cloud_ != &owned_) owned_ = *cloud_;
      pose.translation() -= owned_.origin;
      owned_.sensor_pose = pose;
      cloud_ = &owned_;
    }
  }
  [[nodiscard]] const PointCloud& cloud() const noexcept { return *cloud_; }
  /// A cloud the caller may modify (a copy of a Cloud object).
  [[nodiscard]] PointCloud take() { return cloud_ == &owned_ ? std::move(owned_) : *cloud_; }

 private:
  PointCloud owned_;
  const PointCloud* cloud_ = nullptr;
};

py::dict result_to_dict(PlanarRegionResult&& result) {
  py::dict out = document_to_dict(result.document);
  out["labels"] = vector_to_numpy(std::move(result.labels));
  return out;
}

PyObject* input_error_type = nullptr;

// One odometry step as a dict: poses as (4, 4) arrays, counts, the ICP result and stage timings.
py::dict odometry_step_to_dict(const OdometryStep& step) {
  py::dict out;
  out["T_map_sensor"] = pose_to_array(step.T_map_sensor);
  out["T_map_sensor_predicted"] = pose_to_array(step.T_map_sensor_predicted);
  out["num_points_used"] = step.num_points_used;
  out["num_descriptor_voxels"] = step.num_descriptor_voxels;
  out["num_matches"] = step.num_matches;
  out["num_match_inliers"] = step.num_match_inliers;
  out["descriptor_correction_applied"] = step.descriptor_correction_applied;
  out["converged"] = step.icp.converged;
  out["iterations"] = step.icp.iterations;
  out["num_correspondences"] = step.icp.num_correspondences;
  out["num_plane_correspondences"] = step.icp.num_plane_correspondences;
  out["rmse_m"] = step.icp.rmse_m;
  out["correspondence_bound_m"] = step.correspondence_bound_m;
  const OdometryTimings& t = step.timings;
  py::dict ms;
  ms["preprocess"] = t.preprocess_ms;
  ms["descriptors"] = t.descriptors_ms;
  ms["matching"] = t.matching_ms;
  ms["ransac"] = t.ransac_ms;
  ms["icp"] = t.icp_ms;
  ms["map_update"] = t.map_update_ms;
  ms["total"] = t.total_ms();
  out["timings_ms"] = ms;
  return out;
}

// A ground segmentation as a dict: mask (bool per point), method, cells, ring_plane.
py::dict ground_to_dict(const GroundSegmentation& g) {
  py::array_t<bool> mask(static_cast<py::ssize_t>(g.is_ground.size()));
  auto mm = mask.mutable_unchecked<1>();
  for (std::size_t i = 0; i < g.is_ground.size(); ++i) mm(static_cast<py::ssize_t>(i)) = g.is_ground[i] != 0;
  py::list cells;
  for (const GroundCell& cell : g.cells) {
    py::dict c;
    c["r0"] = cell.r0;
    c["r1"] = cell.r1;
    c["a0"] = cell.a0;
    c["a1"] = cell.a1;
    c["normal"] = vector_to_array(cell.plane.normal);
    c["offset"] = cell.plane.offset;
    c["fitted"] = cell.fitted;
    c["num_points"] = cell.num_points;
    cells.append(c);
  }
  py::dict out;
  out["mask"] = mask;
  out["method"] = ground_method_name(g.method);
  out["cells"] = cells;
  if (g.ring_fit.valid) {
    out["ring_plane"] = py::make_tuple(vector_to_array(g.ring_fit.plane.normal), g.ring_fit.plane.offset);
  } else {
    out["ring_plane"] = py::none();
  }
  return out;
}

// One city scan as a dict: the local map (regions, frame, timings_ms), labels, obstacles, ground.
py::dict city_scan_to_dict(CityScanResult&& result) {
  py::dict out = document_to_dict(result.local);
  out["labels"] = vector_to_numpy(std::move(result.labels));
  out["obstacles"] = vector_to_numpy(std::move(result.obstacles));
  out["ground"] = ground_to_dict(result.ground);
  return out;
}

}  // namespace

PYBIND11_MODULE(_planemap, m) {
  m.doc() = "planemap's C++ core (private: use the planemap package).";

  // planemap.InputError is a ValueError; InvalidArgument is a plain ValueError; a file that
  // cannot be opened is an OSError (FileNotFoundError when it does not exist).
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  input_error_type = input_error.ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      const std::string what = e.what();
      std::error_code ec;
      if (!e.file().empty() && !std::filesystem::exists(e.file(), ec)) {
        PyErr_SetString(PyExc_FileNotFoundError, what.c_str());
      } else if (!e.file().empty() && what.find(": cannot open") != std::string::npos) {
        PyErr_SetString(PyExc_OSError, what.c_str());
      } else {
        PyErr_SetString(input_error_type, what.c_str());
      }
    } catch (const InvalidArgument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const OutputError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const Error& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  py::class_<PointCloud>(m, "Cloud")
      .def_property_readonly("points", &world_points)
      .def_property_readonly("points_relative",
                             [](py::object self) -> py::object {
                               auto& c = self.cast<PointCloud&>();
                               static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float));
                               return read_only(py::array_t<float>(
                                   {static_cast<py::ssize_t>(c.size()), py::ssize_t{3}},
                                   {static_cast<py::ssize_t>(sizeof(Eigen::Vector3f)), static_cast<py::ssize_t>(sizeof(float))},
                                   c.points.empty() ? nullptr : c.points.front().data(), self));
                             })
      .def_property_readonly("origin", [](const PointCloud& c) { return vector_to_array(c.origin); })
      .def_property_readonly("sensor_pose",
                             [](const PointCloud& c) {
                               Eigen::Isometry3d pose = c.sensor_pose;
                               pose.translation() += c.origin;
                               return pose_to_array(pose);
                             })
      .def_property_readonly("intensity", [](py::object self) { return optional_view(self.cast<PointCloud&>().intensity, self); })
      .def_property_readonly("ring", [](py::object self) { return optional_view(self.cast<PointCloud&>().ring, self); })
      .def_property_readonly("time", [](py::object self) { return optional_view(self.cast<PointCloud&>().time, self); })
      .def_property_readonly("label", [](py::object self) { return optional_view(self.cast<PointCloud&>().label, self); })
      .def_property_readonly("extra_fields",
                             [](const PointCloud& c) {
                               py::list names;
                               for (const auto& f : c.extra_fields) names.append(f.name);
                               return names;
                             })
      .def_readonly("width", &PointCloud::width)
      .def_readonly("height", &PointCloud::height)
      .def("__len__", &PointCloud::size);

  m.def(
      "cloud_from_points",
      [](const py::object& points, const py::object& sensor_pose, std::uint32_t width, std::uint32_t height) {
        PointCloud cloud = CloudArgument(points, sensor_pose, NanPolicy::kAllow).take();
        if (width != 0 || height != 1) {
          if (static_cast<std::size_t>(width) * height != cloud.size()) {
            throw py::value_error("width x height = " + std::to_string(width) + " x " + std::to_string(height) +
                                  " does not match " + std::to_string(cloud.size()) + " points");
          }
          cloud.width = width;
          cloud.height = height;
        }
        return cloud;
      },
      py::arg("points"), py::arg("sensor_pose") = py::none(), py::arg("width") = 0, py::arg("height") = 1);

  m.def(
      "read_cloud",
      [](const std::filesystem::path& file, bool allow_nan) {
        ReadOptions options;
        options.allow_nan = allow_nan;
        return read_cloud(file, options);
      },
      py::arg("path"), py::arg("allow_nan") = true);
  m.def(
      "write_cloud", [](const std::filesystem::path& file, const PointCloud& cloud) { write_cloud(file, cloud); },
      py::arg("path"), py::arg("cloud"));

  m.def(
      "simulate",
      [](const std::string& scene, const std::string& sensor, double noise, std::uint64_t seed, int num_scans,
         bool trajectory, double step_m, double dropout, double flying, bool sensor_frame, int width, int height,
         int num_threads) {
        SimulationConfig config;
        config.scene = scene_from_string(scene);
        config.sensor = sensor_from_string(sensor);
        config.range_noise_sigma = noise;
        config.seed = seed;
        config.num_scans = num_scans;
        config.trajectory = trajectory;
        config.step_m = step_m;
        config.dropout_probability = dropout;
        config.flying_point_probability = flying;
        config.points_in_sensor_frame = sensor_frame;
        config.width = width;
        config.height = height;
        config.num_threads = num_threads;
        Simulation sim;
        {
          py::gil_scoped_release release;
          sim = simulate(config);
        }
        py::list scans;
        for (auto& scan : sim.scans) {
          py::dict s;
          s["T_world_sensor"] = pose_to_array(scan.T_world_sensor);
          s["cloud"] = py::cast(std::move(scan.cloud));
          scans.append(s);
        }
        py::list faces, objects;
        for (const auto& face : sim.truth.faces) {
          py::dict f;
          f["id"] = face.id;
          f["object"] = face.object;
          f["normal"] = vector_to_array(face.normal);
          f["offset"] = face.offset;
          f["outline"] = polygon_to_array(face.outline);
          f["steppable"] = face.steppable;
          faces.append(f);
        }
        for (const auto& object : sim.truth.objects) objects.append(py::make_tuple(object.id, object.object));
        py::dict out;
        out["scans"] = scans;
        out["faces"] = faces;
        out["objects"] = objects;
        return out;
      },
      py::arg("scene"), py::arg("sensor"), py::arg("noise"), py::arg("seed"), py::arg("num_scans"),
      py::arg("trajectory"), py::arg("step_m"), py::arg("dropout"), py::arg("flying"), py::arg("sensor_frame"),
      py::arg("width"), py::arg("height"), py::arg("num_threads"));

  m.def("default_navigable_config", [] { return navigable_config_to_dict(NavigableSpaceConfig{}); });
  m.def(
      "check_navigable_config", [](const py::dict& values) { return navigable_config_to_dict(navigable_config_from_dict(values)); },
      py::arg("config"));
  m.def(
      "navigable",
      [](const py::object& points, const py::dict& config, const py::object& sensor_pose) {
        const NavigableSpaceConfig c = navigable_config_from_dict(config);
        const PointCloud cloud = CloudArgument(points, sensor_pose, NanPolicy::kAllow).take();
        NavigableSpaceUpdate update;
        {
          py::gil_scoped_release release;
          NavigableSpacePipeline pipeline(c);
          update = pipeline.update(cloud);
        }
        const NavigableSpaceResult& r = update.result;
        py::dict out = document_to_dict(r.document);
        out["labels"] = vector_to_numpy(std::move(update.labels));
        const auto nv = static_cast<py::ssize_t>(r.obstacle_mesh.vertices.size());
        const auto nt = static_cast<py::ssize_t>(r.obstacle_mesh.triangles.size());
        py::array_t<double> vertices({nv, py::ssize_t{3}});
        py::array_t<std::int32_t> triangles({nt, py::ssize_t{3}});
        auto v = vertices.mutable_unchecked<2>();
        auto t = triangles.mutable_unchecked<2>();
        for (py::ssize_t i = 0; i < nv; ++i)
          for (py::ssize_t k = 0; k < 3; ++k) v(i, k) = r.obstacle_mesh.vertices[static_cast<std::size_t>(i)][k];
        for (py::ssize_t i = 0; i < nt; ++i)
          for (py::ssize_t k = 0; k < 3; ++k) t(i, k) = r.obstacle_mesh.triangles[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)];
        out["mesh_vertices"] = vertices;
        out["mesh_triangles"] = triangles;
        std::vector<double> patches;
        std::vector<std::int32_t> patch_space;
        for (const NavigableSpace& space : r.spaces) {
          for (const Polygon3d& patch : space.patches) {
            if (patch.size() != 4) continue;
            for (const Eigen::Vector3d& corner : patch) patches.insert(patches.end(), {corner.x(), corner.y(), corner.z()});
            patch_space.push_back(space.id);
          }
        }
        const auto np = static_cast<py::ssize_t>(patch_space.size());
        out["patches"] = vector_to_numpy(std::move(patches)).reshape({np, py::ssize_t{4}, py::ssize_t{3}});
        out["patch_space"] = vector_to_numpy(std::move(patch_space));
        std::vector<std::uint8_t> cells = r.grid.cells;
        out["grid"] = vector_to_numpy(std::move(cells)).reshape({static_cast<py::ssize_t>(r.grid.height), static_cast<py::ssize_t>(r.grid.width)});
        out["grid_resolution"] = r.grid.resolution;
        out["grid_origin"] = py::make_tuple(r.grid.origin.x(), r.grid.origin.y());
        return out;
      },
      py::arg("points"), py::arg("config"), py::arg("sensor_pose") = py::none());
  m.def("default_region_config", [] { return region_config_to_dict(PlanarRegionConfig{}); });
  m.def("default_ground_settings", [] { return ground_settings_to_dict(GroundSegmentationSettings{}); });
  m.def(
      "check_region_config", [](const py::dict& values) { return region_config_to_dict(region_config_from_dict(values)); },
      py::arg("config"));

  py::class_<PlanarRegionPipeline>(m, "RegionPipeline")
      .def(py::init([](const py::dict& config) { return std::make_unique<PlanarRegionPipeline>(region_config_from_dict(config)); }),
           py::arg("config"))
      .def(
          "update",
          [](PlanarRegionPipeline& pipeline, const py::object& points, const py::object& sensor_pose,
             const py::object& T_map_cloud) {
            const CloudArgument argument(points, sensor_pose, NanPolicy::kAllow);
            const PointCloud& cloud = argument.cloud();
            const Eigen::Isometry3d T = pose_from_object(T_map_cloud, "T_map_cloud");
            PlanarRegionResult result;
            {
              py::gil_scoped_release release;
              result = pipeline.update(cloud, T);
            }
            return result_to_dict(std::move(result));
          },
          py::arg("points"), py::arg("sensor_pose") = py::none(), py::arg("T_map_cloud") = py::none())
      .def_property_readonly("config", [](const PlanarRegionPipeline& p) { return region_config_to_dict(p.config()); });

  // The C++ pipeline timed on its own (bench/python_overhead.py compares the Python API to it):
  // milliseconds of each of `repeats` first updates of a fresh pipeline, conversions excluded.
  m.def(
      "_time_region_update_cpp",
      [](const PointCloud& cloud, const py::dict& config, int repeats) {
        const PlanarRegionConfig c = region_config_from_dict(config);
        std::vector<double> ms;
        py::gil_scoped_release release;
        for (int r = 0; r < repeats; ++r) {
          PlanarRegionPipeline pipeline(c);
          const auto start = std::chrono::steady_clock::now();
          const PlanarRegionResult result = pipeline.update(cloud);
          ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
          (void)result;
        }
        return ms;
      },
      py::arg("cloud"), py::arg("config"), py::arg("repeats"));

  m.def("default_odometry_config", [] { return odometry_config_to_dict(OdometryConfig{}); });
  m.def(
      "check_odometry_config", [](const py::dict& values) { return odometry_config_to_dict(odometry_config_from_dict(values)); },
      py::arg("config"));
  py::class_<OdometryPipeline>(m, "OdometryPipeline")
      .def(py::init([](const py::dict& config) { return std::make_unique<OdometryPipeline>(odometry_config_from_dict(config)); }),
           py::arg("config"))
      .def(
          "register_scan",
          [](OdometryPipeline& pipeline, const py::object& points, const py::object& sensor_pose, const py::object& guess) {
            const CloudArgument argument(points, sensor_pose, NanPolicy::kAllow);
            std::optional<Eigen::Isometry3d> T_guess;
            if (!guess.is_none()) T_guess = pose_from_object(guess, "T_map_sensor_guess");
            OdometryStep step;
            {
              py::gil_scoped_release release;
              step = pipeline.register_scan(argument.cloud(), T_guess);
            }
            return odometry_step_to_dict(step);
          },
          py::arg("points"), py::arg("sensor_pose") = py::none(), py::arg("T_map_sensor_guess") = py::none())
      .def_property_readonly("poses",
                             [](const OdometryPipeline& p) {
                               const auto n = static_cast<py::ssize_t>(p.poses().size());
                               py::array_t<double> out({n, py::ssize_t{4}, py::ssize_t{4}});
                               auto o = out.mutable_unchecked<3>();
                               for (py::ssize_t i = 0; i < n; ++i)
                                 for (py::ssize_t r = 0; r < 4; ++r)
                                   for (py::ssize_t c = 0; c < 4; ++c) o(i, r, c) = p.poses()[static_cast<std::size_t>(i)].matrix()(r, c);
                               return out;
                             })
      .def("global_map", [](const OdometryPipeline& p) { return p.global_map(); })
      .def("local_map_points",
           [](const OdometryPipeline& p) {
             const std::vector<Eigen::Vector3d> points = p.local_map().points();
             py::array_t<double> out({static_cast<py::ssize_t>(points.size()), py::ssize_t{3}});
             auto o = out.mutable_unchecked<2>();
             for (std::size_t i = 0; i < points.size(); ++i)
               for (py::ssize_t k = 0; k < 3; ++k) o(static_cast<py::ssize_t>(i), k) = points[i](k);
             return out;
           })
      .def("save_state", [](const OdometryPipeline& p, const std::filesystem::path& file) { p.save_state(file); }, py::arg("path"))
      .def("load_state", [](OdometryPipeline& p, const std::filesystem::path& file) { p.load_state(file); }, py::arg("path"))
      .def_property_readonly("config", [](const OdometryPipeline& p) { return odometry_config_to_dict(p.config()); });

  m.def("default_plane_settings", [] { return plane_settings_to_dict(PlaneExtractionSettings{}); });
  m.def(
      "extract_planes",
      [](const py::object& points, const py::dict& settings, const py::object& sensor_pose, const py::object& indices) {
        const CloudArgument argument(points, sensor_pose, NanPolicy::kAllow);
        const PointCloud& cloud = argument.cloud();
        std::vector<std::size_t> selected;
        if (indices.is_none()) {
          selected = finite_indices(cloud);
        } else {
          const auto array = py::array_t<std::int64_t, py::array::forcecast>::ensure(indices);
          if (!array || array.ndim() != 1) throw py::value_error("indices: expected a 1-D array of point indices");
          selected.reserve(static_cast<std::size_t>(array.shape(0)));
          for (py::ssize_t i = 0; i < array.shape(0); ++i) {
            const std::int64_t index = array.at(i);
            if (index < 0 || static_cast<std::size_t>(index) >= cloud.size()) {
              throw py::value_error("indices: " + std::to_string(index) + " at position " + std::to_string(i) +
                                    " is outside [0, " + std::to_string(cloud.size()) + ")");
            }
            selected.push_back(static_cast<std::size_t>(index));
          }
        }
        const PlaneExtractionSettings s = plane_settings_from_dict(settings);
        PlaneExtractionResult result;
        {
          py::gil_scoped_release release;
          result = extract_planes(cloud, selected, s);
        }
        // Planes of the cloud's points are relative to its origin: back to world coordinates.
        py::list planes;
        for (ExtractedPlane& plane : result.planes) {
          py::dict p;
          p["normal"] = vector_to_array(plane.normal);
          p["offset"] = plane.offset + plane.normal.dot(cloud.origin);
          p["centroid"] = vector_to_array(plane.centroid + cloud.origin);
          p["rms"] = plane.rms;
          p["inliers"] = vector_to_numpy(std::move(plane.inliers));
          planes.append(p);
        }
        py::dict out;
        out["planes"] = planes;
        out["remaining"] = vector_to_numpy(std::move(result.remaining));
        out["tries"] = result.tries;
        out["failed_tries"] = result.failed_tries;
        return out;
      },
      py::arg("points"), py::arg("settings"), py::arg("sensor_pose") = py::none(), py::arg("indices") = py::none());

  m.def(
      "segment_ground",
      [](const py::object& points, const py::dict& settings, const py::object& sensor_pose, const py::object& rings) {
        PointCloud cloud = CloudArgument(points, sensor_pose, NanPolicy::kAllow).take();
        if (!rings.is_none()) {
          const auto r = py::array_t<std::int64_t, py::array::forcecast>::ensure(rings);
          if (!r || r.ndim() != 1 || static_cast<std::size_t>(r.shape(0)) != cloud.size()) {
            throw py::value_error("rings: expected one integer per point (" + std::to_string(cloud.size()) + ")");
          }
          cloud.ring.resize(cloud.size());
          for (py::ssize_t i = 0; i < r.shape(0); ++i) {
            if (r.at(i) < 0 || r.at(i) > 65535) throw py::value_error("rings: value " + std::to_string(r.at(i)) + " at point " + std::to_string(i) + " is outside [0, 65535]");
            cloud.ring[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(r.at(i));
          }
        }
        const GroundSegmentationSettings s = ground_settings_from_dict(settings);
        GroundSegmentation g;
        {
          py::gil_scoped_release release;
          g = segment_ground(cloud, s);
        }
        return ground_to_dict(g);
      },
      py::arg("points"), py::arg("settings"), py::arg("sensor_pose") = py::none(), py::arg("rings") = py::none());

  m.def("default_mean_shift_settings", [] { return mean_shift_settings_to_dict(MeanShiftSettings{}); });
  m.def(
      "check_mean_shift_settings",
      [](const py::dict& values) { return mean_shift_settings_to_dict(mean_shift_settings_from_dict(values)); },
      py::arg("settings"));
  m.def(
      "mean_shift",
      [](const py::object& points, const py::dict& settings) {
        const auto array = py::array_t<double, py::array::forcecast>::ensure(points);
        if (!array) throw py::value_error("points: expected an (N, 2) array of numbers");
        if (array.ndim() != 2 || array.shape(1) != 2) {
          std::string shape;
          for (py::ssize_t d = 0; d < array.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(array.shape(d));
          throw py::value_error("points: expected an (N, 2) array of numbers, got shape (" + shape + ")");
        }
        const MeanShiftSettings s = mean_shift_settings_from_dict(settings);
        std::vector<Eigen::Vector2d> xy(static_cast<std::size_t>(array.shape(0)));
        const auto a = array.unchecked<2>();
        for (py::ssize_t i = 0; i < array.shape(0); ++i) xy[static_cast<std::size_t>(i)] = Eigen::Vector2d(a(i, 0), a(i, 1));
        MeanShiftResult result;
        {
          py::gil_scoped_release release;
          result = mean_shift(xy, s);
        }
        const auto k = static_cast<py::ssize_t>(result.modes.size());
        py::array_t<double> modes({k, py::ssize_t{2}});
        auto mm = modes.mutable_unchecked<2>();
        for (py::ssize_t i = 0; i < k; ++i)
          for (py::ssize_t j = 0; j < 2; ++j) mm(i, j) = result.modes[static_cast<std::size_t>(i)][j];
        py::dict out;
        out["modes"] = modes;
        out["cluster_sizes"] = vector_to_numpy(std::move(result.cluster_sizes));
        out["labels"] = vector_to_numpy(std::move(result.labels));
        return out;
      },
      py::arg("points"), py::arg("settings"));

  m.def("default_city_config", [] { return city_config_to_dict(CityMapConfig{}); });
  m.def(
      "check_city_config", [](const py::dict& values) { return city_config_to_dict(city_config_from_dict(values)); },
      py::arg("config"));
  py::class_<CityMapper>(m, "CityMapper")
      .def(py::init([](const py::dict& config) { return std::make_unique<CityMapper>(city_config_from_dict(config)); }),
           py::arg("config"))
      .def(
          "update",
          [](CityMapper& mapper, const py::object& points, const py::object& sensor_pose, const py::object& T_map_sensor) {
            const CloudArgument argument(points, sensor_pose, NanPolicy::kAllow);
            std::optional<Eigen::Isometry3d> T;
            if (!T_map_sensor.is_none()) T = pose_from_object(T_map_sensor, "T_map_sensor");
            CityScanResult result;
            {
              py::gil_scoped_release release;
              result = T ? mapper.update(argument.cloud(), *T) : mapper.update(argument.cloud());
            }
            return city_scan_to_dict(std::move(result));
          },
          py::arg("points"), py::arg("sensor_pose") = py::none(), py::arg("T_map_sensor") = py::none())
      .def("global_map",
           [](const CityMapper& mapper) {
             RegionsDocument document;
             {
               py::gil_scoped_release release;
               document = mapper.global_map();
             }
             return document_to_dict(document);
           })
      .def("current_id", &CityMapper::current_id, py::arg("id"))
      .def(
          "current_ids",
          [](const CityMapper& mapper, const py::object& labels) {
            const auto raw = py::array::ensure(labels);
            if (!raw || raw.ndim() != 1 || (raw.dtype().kind() != 'i' && raw.dtype().kind() != 'u')) {
              throw py::value_error("labels: expected a 1-D array of integer region ids");
            }
            const auto array = py::array_t<std::int64_t, py::array::forcecast>::ensure(raw);
            std::vector<std::int32_t> out(static_cast<std::size_t>(array.shape(0)));
            const auto a = array.unchecked<1>();
            for (py::ssize_t i = 0; i < array.shape(0); ++i) {
              const std::int64_t value = a(i);
              if (value < std::numeric_limits<std::int32_t>::min() || value > std::numeric_limits<std::int32_t>::max()) {
                throw py::value_error("labels: " + std::to_string(value) + " at position " + std::to_string(i) +
                                      " is not an int32 region id");
              }
              const auto id = static_cast<std::int32_t>(value);
              out[static_cast<std::size_t>(i)] = id < 0 ? id : mapper.current_id(id);
            }
            return vector_to_numpy(std::move(out));
          },
          py::arg("labels"))
      .def_property_readonly("num_scans", &CityMapper::num_scans)
      .def_property_readonly("num_segments", &CityMapper::num_segments)
      .def_property_readonly("memory_bytes", &CityMapper::memory_bytes)
      .def("save_state", [](const CityMapper& mapper, const std::filesystem::path& file) { mapper.save_state(file); }, py::arg("path"))
      .def("load_state", [](CityMapper& mapper, const std::filesystem::path& file) { mapper.load_state(file); }, py::arg("path"))
      .def_property_readonly("config", [](const CityMapper& mapper) { return city_config_to_dict(mapper.config()); });
}
