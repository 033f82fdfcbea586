// Accuracy of navigable space against ground truth (the navigable-space issue's figures).

#include "planemap/navigable_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <array>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "evaluation/face_geometry.hpp"

namespace planemap {
namespace {

using evaluation_detail::face_distance;
using evaluation_detail::point_polygon_distance;

std::uint64_t key2(std::int64_t x, std::int64_t y) { return (static_cast<std::uint64_t>(x + (1LL << 31)) << 32) | static_cast<std::uint64_t>(y + (1LL << 31)); }
std::uint64_t key3(std::int64_t x, std::int64_t y, std::int64_t z) {
  return (static_cast<std::uint64_t>(x + (1LL << 20)) << 42) | (static_cast<std::uint64_t>(y + (1LL << 20)) << 21) | static_cast<std::uint64_t>(z + (1LL << 20));
}

// The object a face belongs to: its name up to the face's own words ("box 0 side 2" -> "box 0",
// "wall side 1" -> "wall", "building north 0 facade 3" -> "building north 0").
std::string object_name(const std::string& name) {
  static const std::set<std::string> face_words{"top", "bottom", "side", "facade", "door", "window", "tread", "riser", "back"};
  std::istringstream words(name);
  std::string word, out;
  while (words >> word) {
    if (!out.empty() && face_words.count(word) != 0) break;
    out += (out.empty() ? "" : " ") + word;
  }
  return out;
}

// Closest distance from p to triangle abc (Ericson, Real-Time Collision Detection 5.1.5).
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

// Triangles binned by their bounding boxes, for distance queries up to the bin size.
class TriangleBins {
 public:
  TriangleBins(const TriangleMesh& mesh, double bin) : mesh_(mesh), bin_(bin) {
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      Eigen::Vector3d lo = mesh.vertices[static_cast<std::size_t>(mesh.triangles[t][0])], hi = lo;
      for (const std::int32_t v : mesh.triangles[t]) {
        lo = lo.cwiseMin(mesh.vertices[static_cast<std::size_t>(v)]);
        hi = hi.cwiseMax(mesh.vertices[static_cast<std::size_t>(v)]);
      }
      const Eigen::Vector3i l = (lo / bin).array().floor().cast<int>(), h = (hi / bin).array().floor().cast<int>();
      for (int x = l.x(); x <= h.x(); ++x)
        for (int y = l.y(); y <= h.y(); ++y)
          for (int z = l.z(); z <= h.z(); ++z) bins_[key3(x, y, z)].push_back(static_cast<std::int32_t>(t));
    }
  }
  // Whether a triangle lies within @p radius (<= bin) of @p p.
  [[nodiscard]] bool within(const Eigen::Vector3d& p, double radius) const {
    const Eigen::Vector3i l = ((p.array() - radius) / bin_).floor().cast<int>(), h = ((p.array() + radius) / bin_).floor().cast<int>();
    for (int x = l.x(); x <= h.x(); ++x)
      for (int y = l.y(); y <= h.y(); ++y)
        for (int z = l.z(); z <= h.z(); ++z) {
          const auto it = bins_.find(key3(x, y, z));
          if (it == bins_.end()) continue;
          for (const std::int32_t t : it->second) {
            const auto& tri = mesh_.triangles[static_cast<std::size_t>(t)];
            if (point_triangle_distance(p, mesh_.vertices[static_cast<std::size_t>(tri[0])], mesh_.vertices[static_cast<std::size_t>(tri[1])],
                                        mesh_.vertices[static_cast<std::size_t>(tri[2])]) <= radius)
              return true;
          }
        }
    return false;
  }

 private:
  const TriangleMesh& mesh_;
  double bin_;
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> bins_;
};

// The face under a patch sample: faces binned by their x-y bounds (1 m bins).
class FaceBins {
 public:
  explicit FaceBins(const GroundTruth& truth) : truth_(truth) {
    for (std::size_t f = 0; f < truth.faces.size(); ++f) {
      const GroundTruthFace& face = truth.faces[f];
      if (std::abs(face.normal.z()) < 0.3 || face.outline.size() < 3) continue;  // walls carry no patch
      Eigen::Vector2d lo = face.outline[0].head<2>(), hi = lo;
      for (const auto& v : face.outline) {
        lo = lo.cwiseMin(v.head<2>());
        hi = hi.cwiseMax(v.head<2>());
      }
      if ((hi - lo).maxCoeff() > 2000.0) continue;
      for (auto x = static_cast<std::int64_t>(std::floor(lo.x())); x <= static_cast<std::int64_t>(std::floor(hi.x())); ++x)
        for (auto y = static_cast<std::int64_t>(std::floor(lo.y())); y <= static_cast<std::int64_t>(std::floor(hi.y())); ++y)
          bins_[key2(x, y)].push_back(static_cast<std::int32_t>(f));
    }
  }
  // -1: no face; else the face index whose plane is within max_dz of p and whose outline holds p's x-y.
  [[nodiscard]] std::int32_t face_at(const Eigen::Vector3d& p, double max_dz) const {
    const auto it = bins_.find(key2(static_cast<std::int64_t>(std::floor(p.x())), static_cast<std::int64_t>(std::floor(p.y()))));
    if (it == bins_.end()) return -1;
    std::int32_t best = -1;
    double best_dz = max_dz;
    for (const std::int32_t f : it->second) {
      const GroundTruthFace& face = truth_.faces[static_cast<std::size_t>(f)];
      const double z = (face.offset - face.normal.x() * p.x() - face.normal.y() * p.y()) / face.normal.z();
      if (std::abs(z - p.z()) > best_dz || !inside(face, p)) continue;
      best = f;
      best_dz = std::abs(z - p.z());
    }
    return best;
  }

 private:
  static bool inside(const GroundTruthFace& face, const Eigen::Vector3d& p) {  // convex outline, either orientation in x-y
    int sign = 0;
    for (std::size_t k = 0; k < face.outline.size(); ++k) {
      const Eigen::Vector2d a = face.outline[k].head<2>(), b = face.outline[(k + 1) % face.outline.size()].head<2>();
      const double cross = (b - a).x() * (p.y() - a.y()) - (b - a).y() * (p.x() - a.x());
      if (std::abs(cross) < 1e-12) continue;
      const int s = cross > 0 ? 1 : -1;
      if (sign != 0 && s != sign) return false;
      sign = s;
    }
    return true;
  }
  const GroundTruth& truth_;
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> bins_;
};

// A ground-truth point and the id of the object (or drivable face) it lies on.
struct LabelledPoint {
  Eigen::Vector3d p;
  std::int32_t object = -1;
};

// Labelled points binned in cubes, for the bridging test: which object a mesh vertex lies on, and
// how close two objects come.
class PointBins {
 public:
  /// @p faces: per object id, its true faces (none for curved objects: barrels' mantles, cars, trees).
  PointBins(const std::vector<LabelledPoint>& points, std::vector<std::vector<const GroundTruthFace*>> faces, double bin)
      : points_(points), faces_(std::move(faces)), bin_(bin) {
    for (std::size_t i = 0; i < points.size(); ++i) bins_[key_of(points[i].p)].push_back(static_cast<std::uint32_t>(i));
  }

  struct Bridge {
    std::int32_t first = -1, second = -1;
    double gap = 0.0;
  };

  // Two of the triangle's vertices lie on different objects (their nearest point within
  // @p on_distance) and no point of the one comes within @p gap of a point of the other anywhere: the objects are
  // apart (objects that touch, a box on a shelf, walls at a corner, are not bridged).
  [[nodiscard]] std::optional<Bridge> bridge(const std::array<Eigen::Vector3d, 3>& v, double on_distance, double gap) {
    std::array<std::int32_t, 3> on{};
    for (std::size_t k = 0; k < 3; ++k) on[k] = object_at(v[k], on_distance);
    for (std::size_t a = 0; a < 3; ++a) {
      for (std::size_t b = a + 1; b < 3; ++b) {
        if (on[a] < 0 || on[b] < 0 || on[a] == on[b]) continue;
        const std::int32_t first = std::min(on[a], on[b]), second = std::max(on[a], on[b]);
        const double closest = closest_approach(first, second, gap);
        if (closest > gap) return Bridge{first, second, closest};
      }
    }
    return std::nullopt;
  }

 private:
  [[nodiscard]] std::uint64_t key_of(const Eigen::Vector3d& p) const {
    return key3(static_cast<std::int64_t>(std::floor(p.x() / bin_)), static_cast<std::int64_t>(std::floor(p.y() / bin_)),
                static_cast<std::int64_t>(std::floor(p.z() / bin_)));
  }

  // Calls f(point index) for the points in the bins that a ball (centre, radius) overlaps.
  template <typename F>
  void for_each_near(const Eigen::Vector3d& centre, double radius, F&& f) const {
    const Eigen::Vector3d lo = (centre.array() - radius) / bin_, hi = (centre.array() + radius) / bin_;
    for (auto x = static_cast<std::int64_t>(std::floor(lo.x())); x <= static_cast<std::int64_t>(std::floor(hi.x())); ++x)
      for (auto y = static_cast<std::int64_t>(std::floor(lo.y())); y <= static_cast<std::int64_t>(std::floor(hi.y())); ++y)
        for (auto z = static_cast<std::int64_t>(std::floor(lo.z())); z <= static_cast<std::int64_t>(std::floor(hi.z())); ++z) {
          const auto it = bins_.find(key3(x, y, z));
          if (it == bins_.end()) continue;
          for (const std::uint32_t i : it->second)
            if ((points_[i].p - centre).squaredNorm() <= radius * radius) f(i);
        }
  }

  // The object of the point nearest to p within radius, or -1.
  [[nodiscard]] std::int32_t object_at(const Eigen::Vector3d& p, double radius) const {
    double best = std::numeric_limits<double>::infinity();
    std::int32_t object = -1;
    for_each_near(p, radius, [&](std::uint32_t i) {
      const double d = (points_[i].p - p).squaredNorm();
      if (d < best) best = d, object = points_[i].object;
    });
    return object;
  }

  // How close objects a and b come, once per pair: their observed points (searched up to
  // @p reach), and where they have true faces, the faces (two objects that touch where the sensor
  // saw neither, a shelf board at its panel seen edge-on, are still touching). Stops early at the
  // first pair within reach; infinity when nothing came within reach.
  [[nodiscard]] double closest_approach(std::int32_t a, std::int32_t b, double reach) {
    const std::uint64_t pair = (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
    if (const auto known = closest_.find(pair); known != closest_.end()) return known->second;
    double best = std::numeric_limits<double>::infinity();
    const auto& of_a = points_of(a);
    const auto& of_b = points_of(b);
    for (std::size_t k = 0; k < of_a.size() && best > reach; ++k) {
      const Eigen::Vector3d& p = points_[of_a[k]].p;
      for_each_near(p, reach, [&](std::uint32_t i) {
        if (points_[i].object == b) best = std::min(best, (points_[i].p - p).norm());
      });
    }
    const auto to_faces = [&](const Eigen::Vector3d& p, std::int32_t object) {
      for (const GroundTruthFace* face : faces_[static_cast<std::size_t>(object)]) best = std::min(best, point_polygon_distance(p, *face));
    };
    for (std::size_t k = 0; k < of_a.size() && best > reach; ++k) to_faces(points_[of_a[k]].p, b);
    for (std::size_t k = 0; k < of_b.size() && best > reach; ++k) to_faces(points_[of_b[k]].p, a);
    for (const GroundTruthFace* fa : faces_[static_cast<std::size_t>(a)])
      for (const GroundTruthFace* fb : faces_[static_cast<std::size_t>(b)])
        if (best > reach) best = std::min(best, face_distance(*fa, *fb, 0.01, reach));
    closest_.emplace(pair, best);
    return best;
  }

  // The indices of object o's points.
  const std::vector<std::uint32_t>& points_of(std::int32_t o) {
    if (by_object_.empty()) {
      for (std::uint32_t i = 0; i < points_.size(); ++i) {
        if (points_[i].object < 0) continue;
        if (by_object_.size() <= static_cast<std::size_t>(points_[i].object)) by_object_.resize(static_cast<std::size_t>(points_[i].object) + 1);
        by_object_[static_cast<std::size_t>(points_[i].object)].push_back(i);
      }
    }
    static const std::vector<std::uint32_t> none;
    return static_cast<std::size_t>(o) < by_object_.size() ? by_object_[static_cast<std::size_t>(o)] : none;
  }

  const std::vector<LabelledPoint>& points_;
  std::vector<std::vector<const GroundTruthFace*>> faces_;
  double bin_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> bins_;
  std::unordered_map<std::uint64_t, double> closest_;
  std::vector<std::vector<std::uint32_t>> by_object_;
};

}  // namespace

bool is_drivable_face(const GroundTruthFace& face) {
  if (!face.steppable) return false;
  const std::string first = face.object.substr(0, face.object.find(' '));
  return first == "ground" || first == "floor" || first == "ramp" || first == "platform" || first == "road" || first == "sidewalk";
}

NavigableEvaluation evaluate_navigable(const NavigableSpaceResult& result, const GroundTruth& truth, const std::vector<PointCloud>& scans,
                                       const NavigableEvaluationSettings& settings) {
  NavigableEvaluation out;
  const double cell = settings.cell;
  std::unordered_set<std::int32_t> drivable;
  for (const GroundTruthFace& face : truth.faces)
    if (is_drivable_face(face)) drivable.insert(face.id);
  // 1. The patches rasterized: per x-y cell the heights of the patches over it.
  std::unordered_map<std::uint64_t, std::vector<float>> patch_heights;
  std::vector<Eigen::Vector3d> samples;
  for (const NavigableSpace& space : result.spaces) {
    for (std::size_t k = 0; k < space.patches.size(); ++k) {
      const Polygon3d& patch = space.patches[k];
      if (patch.size() != 4) continue;
      const NavigableLeaf& leaf = result.leaves[static_cast<std::size_t>(space.leaves[k])];
      const auto x0 = static_cast<std::int64_t>(std::floor(patch[0].x() / cell + 0.5)), x1 = static_cast<std::int64_t>(std::floor(patch[2].x() / cell - 0.5));
      const auto y0 = static_cast<std::int64_t>(std::floor(patch[0].y() / cell + 0.5)), y1 = static_cast<std::int64_t>(std::floor(patch[2].y() / cell - 0.5));
      for (std::int64_t x = x0; x <= x1; ++x)
        for (std::int64_t y = y0; y <= y1; ++y) {
          const double cx = (static_cast<double>(x) + 0.5) * cell, cy = (static_cast<double>(y) + 0.5) * cell;
          const double z = (leaf.offset - leaf.normal.x() * cx - leaf.normal.y() * cy) / leaf.normal.z();
          patch_heights[key2(x, y)].push_back(static_cast<float>(z));
          samples.emplace_back(cx, cy, z);
        }
    }
  }
  // 2. Coverage: drivable cells (with their points' heights) under a patch.
  std::unordered_map<std::uint64_t, float> drivable_cells;
  std::unordered_map<std::uint64_t, char> object_cells;  // x-y cells (object_radius) holding non-drivable, non-face points
  std::map<std::string, std::vector<Eigen::Vector3d>> obstacle_points;
  std::unordered_map<std::int32_t, std::string> name_of;
  for (const GroundTruthFace& face : truth.faces) name_of[face.id] = object_name(face.object);
  for (const GroundTruthObject& object : truth.objects) name_of[object.id] = object_name(object.object);
  const double r = settings.object_radius;
  std::map<std::string, std::size_t> beyond_range;
  std::vector<LabelledPoint> labelled;  // every labelled point, for the bridging test
  std::vector<std::string> names;
  std::unordered_map<std::string, std::int32_t> ids;
  const auto name_id = [&](const std::string& name) {
    const auto [it, added] = ids.try_emplace(name, static_cast<std::int32_t>(names.size()));
    if (added) names.push_back(name);
    return it->second;
  };
  for (const PointCloud& scan : scans) {
    for (std::size_t i = 0; i < scan.size(); ++i) {
      if (scan.label.empty() || scan.label[i] < 0 || !scan.points[i].allFinite()) continue;
      const Eigen::Vector3d p = scan.world_point(i);
      const std::string& name = name_of[scan.label[i]];
      // Drivable faces are ground, no object: a mesh that meets them is not bridging.
      labelled.push_back({p, drivable.count(scan.label[i]) != 0 ? -1 : name_id(name)});
      if (drivable.count(scan.label[i]) != 0) {
        drivable_cells.emplace(key2(static_cast<std::int64_t>(std::floor(p.x() / cell)), static_cast<std::int64_t>(std::floor(p.y() / cell))),
                               static_cast<float>(p.z()));
        continue;
      }
      if (truth.find_object(scan.label[i]) != nullptr)
        object_cells[key2(static_cast<std::int64_t>(std::floor(p.x() / r)), static_cast<std::int64_t>(std::floor(p.y() / r)))] = 1;
      // The map takes no hits beyond its range: such points cannot be meshed.
      if ((scan.points[i].cast<double>() - scan.sensor_origin()).norm() > settings.max_range) {
        ++beyond_range[name];
        continue;
      }
      obstacle_points[name].push_back(p);
    }
  }
  std::size_t covered = 0;
  for (const auto& [key, z] : drivable_cells) {
    const auto it = patch_heights.find(key);
    if (it == patch_heights.end()) continue;
    if (std::any_of(it->second.begin(), it->second.end(), [&](float h) { return std::abs(h - z) <= settings.max_height_error; })) ++covered;
  }
  out.drivable_cells = drivable_cells.size();
  out.coverage = out.drivable_cells == 0 ? 0.0 : static_cast<double>(covered) / static_cast<double>(out.drivable_cells);
  // 3. Patch samples: on a drivable face, on another face or object, or over nothing.
  const FaceBins faces(truth);
  std::size_t good = 0, obstacle = 0, nothing = 0;
  for (const Eigen::Vector3d& s : samples) {
    const std::int32_t f = faces.face_at(s, settings.max_height_error);
    if (f >= 0) {
      (is_drivable_face(truth.faces[static_cast<std::size_t>(f)]) ? good : obstacle) += 1;
      continue;
    }
    bool near_object = false;
    const auto cx = static_cast<std::int64_t>(std::floor(s.x() / r)), cy = static_cast<std::int64_t>(std::floor(s.y() / r));
    for (std::int64_t dx = -1; dx <= 1 && !near_object; ++dx)
      for (std::int64_t dy = -1; dy <= 1 && !near_object; ++dy) near_object = object_cells.count(key2(cx + dx, cy + dy)) != 0;
    (near_object ? obstacle : nothing) += 1;
    if (!near_object) out.over_nothing_samples.push_back(s);
  }
  for (const NavigableSpace& space : result.spaces) out.patch_area += space.patch_area;
  const double n = std::max<double>(1.0, static_cast<double>(samples.size()));
  out.on_drivable = static_cast<double>(good) / n;
  out.on_obstacle = static_cast<double>(obstacle) / n;
  out.over_nothing = static_cast<double>(nothing) / n;
  // 4. Obstacles: their points within mesh_distance of the mesh.
  const TriangleBins bins(result.obstacle_mesh, 0.1);
  for (const auto& [name, points] : obstacle_points) {
    if (points.size() < 50) continue;
    std::size_t near = 0;
    for (const Eigen::Vector3d& p : points) near += bins.within(p, settings.mesh_distance) ? 1 : 0;
    const auto beyond = beyond_range.find(name);
    out.obstacles.push_back({name, points.size(), beyond == beyond_range.end() ? 0 : beyond->second,
                             static_cast<double>(near) / static_cast<double>(points.size())});
  }
  // 5. Triangles that bridge two objects apart.
  std::vector<std::vector<const GroundTruthFace*>> faces_of(names.size());
  for (const GroundTruthFace& face : truth.faces) {
    const auto id = ids.find(name_of[face.id]);
    if (id != ids.end() && drivable.count(face.id) == 0) faces_of[static_cast<std::size_t>(id->second)].push_back(&face);
  }
  PointBins objects(labelled, std::move(faces_of), 0.1);
  for (std::size_t t = 0; t < result.obstacle_mesh.triangles.size(); ++t) {
    std::array<Eigen::Vector3d, 3> v;
    for (std::size_t k = 0; k < 3; ++k) v[k] = result.obstacle_mesh.vertices[static_cast<std::size_t>(result.obstacle_mesh.triangles[t][k])];
    if (auto bridge = objects.bridge(v, settings.mesh_distance, settings.bridge_gap)) {
      out.bridging.push_back({t, names[static_cast<std::size_t>(bridge->first)], names[static_cast<std::size_t>(bridge->second)], bridge->gap});
    }
  }
  return out;
}

}  // namespace planemap
