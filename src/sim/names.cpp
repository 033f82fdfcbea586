// Names of scenes and sensors (CLI and file values) and ground-truth look-ups.

#include <algorithm>
#include <string>

#include "planemap/error.hpp"
#include "planemap/simulate.hpp"

namespace planemap {
namespace {

// Lists the valid names of an enum, for error messages.
template <typename Kind>
std::string valid_names(const std::vector<Kind>& kinds) {
  std::string out;
  for (const auto kind : kinds) out += (out.empty() ? "" : ", ") + std::string(to_string(kind));
  return out;
}

}  // namespace

std::string_view to_string(SceneKind scene) noexcept {
  switch (scene) {
    case SceneKind::kDefault: return "default";
    case SceneKind::kStairs: return "stairs";
    case SceneKind::kCinder: return "cinder";
    case SceneKind::kStones: return "stones";
    case SceneKind::kMixed: return "mixed";
    case SceneKind::kRoom: return "room";
    case SceneKind::kStreet: return "street";
  }
  return "unknown";
}

std::string_view to_string(SensorKind sensor) noexcept {
  switch (sensor) {
    case SensorKind::kSpinningLidar: return "spinning";
    case SensorKind::kVelodyneHdl64: return "velodyne";
    case SensorKind::kDepthCamera: return "depth";
  }
  return "unknown";
}

std::vector<SceneKind> all_scenes() {
  return {SceneKind::kDefault, SceneKind::kStairs, SceneKind::kCinder, SceneKind::kStones,
          SceneKind::kMixed,   SceneKind::kRoom,   SceneKind::kStreet};
}

std::vector<SensorKind> all_sensors() {
  return {SensorKind::kSpinningLidar, SensorKind::kVelodyneHdl64, SensorKind::kDepthCamera};
}

SceneKind scene_from_string(std::string_view name) {
  for (const auto scene : all_scenes()) {
    if (to_string(scene) == name) return scene;
  }
  throw InvalidArgument("unknown scene '" + std::string(name) + "' (valid: " + valid_names(all_scenes()) + ")");
}

SensorKind sensor_from_string(std::string_view name) {
  for (const auto sensor : all_sensors()) {
    if (to_string(sensor) == name) return sensor;
  }
  throw InvalidArgument("unknown sensor '" + std::string(name) + "' (valid: " + valid_names(all_sensors()) + ")");
}

Eigen::AlignedBox3d GroundTruth::terrain_bounds(double margin) const {
  Eigen::AlignedBox3d bounds;
  for (const auto& face : faces) {
    if (face.id == 0) continue;  // the ground is unbounded
    for (const auto& v : face.outline) bounds.extend(v);
  }
  if (!bounds.isEmpty()) {
    bounds.min().array() -= margin;
    bounds.max().array() += margin;
  }
  return bounds;
}

const GroundTruthFace* GroundTruth::find_face(std::int32_t id) const noexcept {
  // simulate() assigns ids in order, so faces are sorted by id: binary search first.
  const auto it = std::lower_bound(faces.begin(), faces.end(), id,
                                   [](const GroundTruthFace& f, std::int32_t v) { return f.id < v; });
  if (it != faces.end() && it->id == id) return &*it;
  // Not sorted (built by hand): a linear search is still right.
  const auto linear = std::find_if(faces.begin(), faces.end(), [&](const GroundTruthFace& f) { return f.id == id; });
  return linear != faces.end() ? &*linear : nullptr;
}

const GroundTruthObject* GroundTruth::find_object(std::int32_t id) const noexcept {
  const auto it = std::lower_bound(objects.begin(), objects.end(), id,
                                   [](const GroundTruthObject& o, std::int32_t v) { return o.id < v; });
  if (it != objects.end() && it->id == id) return &*it;
  const auto linear =
      std::find_if(objects.begin(), objects.end(), [&](const GroundTruthObject& o) { return o.id == id; });
  return linear != objects.end() ? &*linear : nullptr;
}

}  // namespace planemap
