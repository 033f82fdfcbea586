#pragma once
// Conversions between numpy / Python objects and planemap's C++ types, shared by the bindings.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "planemap/point_cloud.hpp"
#include "planemap/regions.hpp"

namespace planemap::python {

namespace py = pybind11;

/// What a caller's points may contain.
enum class NanPolicy { kAllow, kRefuse };

/// A cloud from an (N, 3) float32 / float64 array in any memory order (read through its strides,
/// no intermediate copy). Float64 coordinates beyond 1e4 m are re-centred like the file readers do
/// (PointCloud::origin = first finite point floored to whole metres). Unorganized (width = N).
/// @throws py::value_error for a wrong shape or dtype, Inf coordinates, or NaN with kRefuse.
[[nodiscard]] PointCloud cloud_from_array(const py::array& points, NanPolicy nan, const char* what = "points");

/// A pose from None (identity), a (3,) position or a (4, 4) homogeneous rigid transform.
/// @throws py::value_error for another shape, non-finite values or a non-rigid 4 x 4.
[[nodiscard]] Eigen::Isometry3d pose_from_object(const py::object& pose, const char* what);

/// (4, 4) float64 homogeneous matrix.
[[nodiscard]] py::array_t<double> pose_to_array(const Eigen::Isometry3d& pose);

/// (3,) float64.
[[nodiscard]] py::array_t<double> vector_to_array(const Eigen::Vector3d& v);

/// (M, 3) float64.
[[nodiscard]] py::array_t<double> polygon_to_array(const std::vector<Eigen::Vector3d>& polygon);

/// A 1-D numpy array that takes over @p values (no copy).
template <typename T>
[[nodiscard]] py::array_t<T> vector_to_numpy(std::vector<T>&& values) {
  auto* owner = new std::vector<T>(std::move(values));
  py::capsule free_owner(owner, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>({static_cast<py::ssize_t>(owner->size())}, {static_cast<py::ssize_t>(sizeof(T))}, owner->data(),
                        free_owner);
}

/// A regions document as a dict: frame, timings_ms, regions (a list of dicts of numpy arrays).
[[nodiscard]] py::dict document_to_dict(const RegionsDocument& document);

}  // namespace planemap::python
