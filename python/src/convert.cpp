#include "convert.hpp"

#include <cmath>
#include <cstring>

namespace planemap::python {
namespace {

// Reads element (i, j) of a 2-D float array through its byte strides.
template <typename T>
Eigen::Vector3d read_row(const char* base, py::ssize_t row_stride, py::ssize_t col_stride, py::ssize_t i) {
  Eigen::Vector3d p;
  for (int j = 0; j < 3; ++j) {
    T value;
    std::memcpy(&value, base + i * row_stride + j * col_stride, sizeof(T));
    p[j] = static_cast<double>(value);
  }
  return p;
}

template <typename T>
PointCloud fill_cloud(const py::array& points, NanPolicy nan, const char* what) {
  const auto n = points.shape(0);
  const char* base = static_cast<const char*>(points.data());
  const py::ssize_t rs = points.strides(0);
  const py::ssize_t cs = points.strides(1);
  PointCloud cloud;
  cloud.points.resize(static_cast<std::size_t>(n));
  // Re-centre far float64 coordinates on the first finite point (as the readers do).
  bool far = false;
  std::size_t first_finite = static_cast<std::size_t>(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = read_row<T>(base, rs, cs, i);
    if (p.array().isInf().any()) {
      throw py::value_error(std::string(what) + ": point " + std::to_string(i) + " has an infinite coordinate");
    }
    if (p.array().isNaN().any()) {
      if (nan == NanPolicy::kRefuse) {
        throw py::value_error(std::string(what) + ": point " + std::to_string(i) +
                              " has a NaN coordinate (NaN is not allowed here)");
      }
      continue;
    }
    if (first_finite == static_cast<std::size_t>(n)) first_finite = static_cast<std::size_t>(i);
    if (p.cwiseAbs().maxCoeff() > 1e4) far = true;
  }
  if (far && sizeof(T) == 8) {
    cloud.origin = read_row<T>(base, rs, cs, static_cast<py::ssize_t>(first_finite)).array().floor().matrix();
  }
  for (py::ssize_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = read_row<T>(base, rs, cs, i) - cloud.origin;
    cloud.points[static_cast<std::size_t>(i)] = p.cast<float>();
  }
  cloud.set_unorganized();
  return cloud;
}

py::array_t<double> rows_to_array(const double* data, py::ssize_t rows, py::ssize_t cols) {
  py::array_t<double> out({rows, cols});
  if (rows * cols > 0) std::memcpy(out.mutable_data(), data, static_cast<std::size_t>(rows * cols) * sizeof(double));
  return out;
}

}  // namespace

PointCloud cloud_from_array(const py::array& points, NanPolicy nan, const char* what) {
  if (points.ndim() != 2 || points.shape(1) != 3) {
    std::string shape = "(";
    for (py::ssize_t d = 0; d < points.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(points.shape(d));
    shape += points.ndim() == 1 ? ",)" : ")";
    throw py::value_error(std::string(what) + ": expected an (N, 3) array, got shape " + shape);
  }
  const py::dtype dtype = points.dtype();
  if (dtype.kind() == 'f' && dtype.itemsize() == 4) return fill_cloud<float>(points, nan, what);
  if (dtype.kind() == 'f' && dtype.itemsize() == 8) return fill_cloud<double>(points, nan, what);
  throw py::value_error(std::string(what) + ": expected float32 or float64 coordinates, got dtype " +
                        py::str(static_cast<const py::object&>(dtype)).cast<std::string>());
}

Eigen::Isometry3d pose_from_object(const py::object& pose, const char* what) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (pose.is_none()) return T;
  const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(pose);
  if (!array) throw py::value_error(std::string(what) + ": expected a (3,) position or a (4, 4) transform");
  if (array.ndim() == 1 && array.shape(0) == 3) {
    T.translation() = Eigen::Vector3d(array.at(0), array.at(1), array.at(2));
    if (!T.translation().allFinite()) throw py::value_error(std::string(what) + ": the position must be finite");
    return T;
  }
  if (array.ndim() != 2 || array.shape(0) != 4 || array.shape(1) != 4) {
    throw py::value_error(std::string(what) + ": expected a (3,) position or a (4, 4) transform");
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = array.at(r, c);
  if (!m.allFinite()) throw py::value_error(std::string(what) + ": the transform must be finite");
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0.0 ||
      (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-12) {
    throw py::value_error(std::string(what) +
                          ": the (4, 4) transform must be rigid (orthonormal rotation, last row 0 0 0 1)");
  }
  T.matrix() = m;
  return T;
}

py::array_t<double> pose_to_array(const Eigen::Isometry3d& pose) {
  py::array_t<double> out({4, 4});
  auto m = out.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = pose.matrix()(r, c);
  return out;
}

py::array_t<double> vector_to_array(const Eigen::Vector3d& v) {
  py::array_t<double> out(3);
  std::memcpy(out.mutable_data(), v.data(), 3 * sizeof(double));
  return out;
}

py::array_t<double> polygon_to_array(const std::vector<Eigen::Vector3d>& polygon) {
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double));
  return rows_to_array(polygon.empty() ? nullptr : polygon.front().data(), static_cast<py::ssize_t>(polygon.size()), 3);
}

py::dict document_to_dict(const RegionsDocument& document) {
  py::list regions;
  for (const PlanarRegion& region : document.regions) {
    py::dict r;
    r["id"] = region.id;
    r["kind"] = region.kind;
    r["normal"] = vector_to_array(region.normal);
    r["offset"] = region.offset;
    r["centroid"] = vector_to_array(region.centroid);
    r["num_points"] = region.num_points;
    r["area"] = region.area;
    r["boundary"] = polygon_to_array(region.boundary);
    py::list holes, convex;
    for (const auto& hole : region.holes) holes.append(polygon_to_array(hole));
    for (const auto& polygon : region.convex_polygons) convex.append(polygon_to_array(polygon));
    r["holes"] = holes;
    r["convex_polygons"] = convex;
    regions.append(r);
  }
  py::dict timings;
  for (const auto& [stage, ms] : document.timings_ms) timings[py::str(stage)] = ms;
  py::dict out;
  out["frame"] = document.frame;
  out["regions"] = regions;
  out["timings_ms"] = timings;
  return out;
}

}  // namespace planemap::python
