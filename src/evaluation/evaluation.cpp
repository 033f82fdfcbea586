#include "planemap/evaluation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <unordered_map>

#include "evaluation/face_geometry.hpp"
#include "planemap/concave_hull.hpp"
#include "planemap/plane_frame.hpp"
#include "planemap/polygon.hpp"

namespace planemap {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A planar polygon in its own 2D frame, for point-on-polygon tests, with a 3D box around it that
// rejects most far-away samples before the exact test.
struct FlatPolygon {
  geometry::PlaneFrame frame;
  geometry::Polygon2 polygon;
  Eigen::AlignedBox3d box;
};

Eigen::AlignedBox3d box_around(const geometry::PlaneFrame& frame, const geometry::Ring2& ring) {
  Eigen::AlignedBox3d box;
  for (const auto& v : ring) box.extend(frame.to_3d(v));
  return box;
}

FlatPolygon flatten(const Polygon3d& ring, const Eigen::Vector3d& normal, double offset) {
  FlatPolygon flat{geometry::make_plane_frame(normal, offset, ring.empty() ? Eigen::Vector3d::Zero() : ring.front()), {}, {}};
  flat.polygon.outer = geometry::project(flat.frame, ring);
  geometry::orient(flat.polygon);
  flat.box = box_around(flat.frame, flat.polygon.outer);
  return flat;
}

// Is @p p on the polygon's plane (within max_distance) and inside it (within tolerance)?
bool on_polygon(const FlatPolygon& flat, const Eigen::Vector3d& p, double max_distance, double tolerance) {
  const double margin = max_distance + tolerance;
  if ((p.array() < flat.box.min().array() - margin).any() || (p.array() > flat.box.max().array() + margin).any()) return false;
  if (std::abs(flat.frame.signed_distance(p)) > max_distance) return false;
  return geometry::contains(flat.polygon, flat.frame.to_2d(p), tolerance);
}

// Grid samples of a 2D polygon (with holes), lifted to 3D.
std::vector<Eigen::Vector3d> samples_of(const FlatPolygon& flat, double spacing) {
  std::vector<Eigen::Vector3d> samples;
  if (flat.polygon.outer.size() < 3) return samples;
  Eigen::Vector2d min = flat.polygon.outer.front(), max = min;
  for (const auto& v : flat.polygon.outer) {
    min = min.cwiseMin(v);
    max = max.cwiseMax(v);
  }
  for (double x = min.x() + 0.5 * spacing; x < max.x(); x += spacing)
    for (double y = min.y() + 0.5 * spacing; y < max.y(); y += spacing)
      if (geometry::contains(flat.polygon, {x, y})) samples.push_back(flat.frame.to_3d({x, y}));
  return samples;
}

struct RegionTruth {
  std::int32_t majority_face = -1;
  double majority_fraction = 0.0;
  bool ground = false;
  std::array<LabelShare, 2> largest{};  // the two largest labels of its points (any label, -1 too)
  std::size_t total = 0;                // its labelled points
};

// Which true face the region's points mostly lie on (the simulator labels every point). The
// majority is taken over faces and non-planar objects alike: a region on a barrel's mantle that
// holds a few points of its lid lies on the barrel, not on the lid (majority_face -1, no normal
// error; its polygons count as off every true face).
std::map<std::int32_t, RegionTruth> match_regions(const std::vector<PointCloud>& clouds, const std::vector<std::int32_t>& labels,
                                                  const GroundTruth& truth, std::int32_t ground_id) {
  std::map<std::int32_t, std::map<std::int32_t, std::size_t>> counts;
  std::size_t offset = 0;
  for (const auto& cloud : clouds) {
    for (std::size_t i = 0; i < cloud.size() && offset + i < labels.size(); ++i) {
      if (labels[offset + i] >= 0) ++counts[labels[offset + i]][cloud.has_label() ? cloud.label[i] : -1];
    }
    offset += cloud.size();
  }
  std::map<std::int32_t, RegionTruth> matches;
  for (const auto& [region, by_face] : counts) {
    std::size_t total = 0, best = 0;
    RegionTruth match;
    for (const auto& [face, n] : by_face) {
      total += n;
      if (n > match.largest[1].points) match.largest[1] = {face, n};
      if (match.largest[1].points > match.largest[0].points) std::swap(match.largest[0], match.largest[1]);
      const bool is_face = truth.find_face(face) != nullptr;
      if (n > best && (is_face || truth.find_object(face) != nullptr)) {
        best = n;
        match.majority_face = is_face ? face : -1;
      }
    }
    match.majority_fraction = total ? static_cast<double>(best) / static_cast<double>(total) : 0.0;
    match.total = total;
    match.ground = match.majority_face == ground_id;
    matches[region] = match;
  }
  return matches;
}

// Observed area of a face: the alpha hull of its labelled points, as flat polygons.
std::vector<FlatPolygon> observed_face(const GroundTruthFace& face, const std::vector<Eigen::Vector3d>& points) {
  const geometry::PlaneFrame frame = geometry::make_plane_frame(face.normal, face.offset, points.front());
  geometry::ConcaveHullSettings hull;
  hull.alpha_radius = 0.05;
  std::vector<FlatPolygon> parts;
  for (const auto& component : geometry::compute_concave_hull(frame, points, hull).components) {
    parts.push_back({frame, component, box_around(frame, component.outer)});
  }
  return parts;
}

// The labelled points of the non-planar objects (barrels, trees, cars), hashed by cells of the face
// distance: a polygon sample near one of them lies on a surface (a barrel's mantle), though on no
// planar face, and a foot put there does not fall.
class ObjectPoints {
 public:
  ObjectPoints(const std::vector<PointCloud>& clouds, const GroundTruth& truth, double radius) : radius_(radius) {
    for (const auto& cloud : clouds) {
      if (!cloud.has_label()) continue;
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        if (cloud.label[i] < 0 || !cloud.points[i].allFinite() || truth.find_object(cloud.label[i]) == nullptr) continue;
        const Eigen::Vector3d p = cloud.world_point(i);
        cells_[key(cell_of(p))].push_back(p);
      }
    }
  }
  /// Is an object point within the radius of @p p?
  [[nodiscard]] bool near(const Eigen::Vector3d& p) const {
    if (cells_.empty()) return false;
    const Eigen::Vector3i c = cell_of(p);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (const auto& q : it->second)
            if ((q - p).squaredNorm() <= radius_ * radius_) return true;
        }
    return false;
  }

 private:
  [[nodiscard]] Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const { return (p / radius_).array().floor().cast<int>(); }
  static std::uint64_t key(const Eigen::Vector3i& c) {
    const auto field = [](int v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFFU; };
    return field(c.x()) | (field(c.y()) << 21) | (field(c.z()) << 42);
  }
  double radius_;
  std::unordered_map<std::uint64_t, std::vector<Eigen::Vector3d>> cells_;
};

// Whether a region's two largest labels are two faces of one continuous surface that together hold
// min_majority of its points.
bool on_one_surface(const RegionTruth& match, const GroundTruth& truth, const RegionEvaluationSettings& settings) {
  const GroundTruthFace* first = truth.find_face(match.largest[0].label);
  const GroundTruthFace* second = truth.find_face(match.largest[1].label);
  if (first == nullptr || second == nullptr) return false;
  const auto together = static_cast<double>(match.largest[0].points + match.largest[1].points);
  if (together < settings.min_majority * static_cast<double>(match.total)) return false;
  return evaluation_detail::faces_join(*first, *second, settings.joined_face_angle_deg, settings.joined_face_distance);
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2), values.end());
  return values[values.size() / 2];
}

}  // namespace

RegionEvaluation evaluate_regions(const RegionsDocument& regions, const std::vector<PointCloud>& clouds,
                                  const std::vector<std::int32_t>& labels, const GroundTruth& truth,
                                  const RegionEvaluationSettings& settings) {
  RegionEvaluation out;
  out.num_regions = static_cast<int>(regions.regions.size());
  const auto matches = match_regions(clouds, labels, truth, settings.ground_id);
  std::vector<FlatPolygon> faces;
  for (const auto& face : truth.faces) faces.push_back(flatten(face.outline, face.normal, face.offset));
  const double sample_area = settings.sample_spacing * settings.sample_spacing;
  const ObjectPoints objects(clouds, truth, settings.max_face_distance);

  // Polygon area on a true face / over nothing, and normal errors, region by region.
  std::vector<FlatPolygon> pieces;
  std::vector<double> normal_errors;
  double on_face_off_ground = 0.0, over_nothing = 0.0;
  for (const auto& region : regions.regions) {
    const auto it = matches.find(region.id);
    const RegionTruth match = it == matches.end() ? RegionTruth{} : it->second;
    if (match.majority_fraction < settings.min_majority) {
      if (on_one_surface(match, truth, settings)) {
        ++out.regions_on_joined_faces;
        out.on_joined_faces.push_back({region.id, match.largest});
      } else {
        ++out.regions_spanning_two_faces;
        out.spanning.push_back({region.id, match.largest});
      }
    }
    if (!match.ground && match.majority_face >= 0) {
      const double cos = std::abs(region.normal.dot(truth.find_face(match.majority_face)->normal));
      normal_errors.push_back(std::acos(std::min(1.0, cos)) * 180.0 / kPi);
    }
    for (const auto& polygon : region.convex_polygons) {
      pieces.push_back(flatten(polygon, region.normal, region.offset));
      for (const auto& sample : samples_of(pieces.back(), settings.sample_spacing)) {
        const bool on_face = std::any_of(faces.begin(), faces.end(), [&](const FlatPolygon& f) {
          return on_polygon(f, sample, settings.max_face_distance, settings.outline_tolerance);
        });
        out.polygon_area += sample_area;
        over_nothing += on_face || objects.near(sample) ? 0.0 : sample_area;
        if (match.ground) continue;
        out.off_ground_area += sample_area;
        on_face_off_ground += on_face ? sample_area : 0.0;
      }
    }
  }
  out.off_ground_on_true_face = out.off_ground_area > 0 ? on_face_off_ground / out.off_ground_area : 1.0;
  out.over_nothing = out.polygon_area > 0 ? over_nothing / out.polygon_area : 0.0;
  out.median_normal_error_deg = median(normal_errors);

  // Coverage of each observed steppable face by the polygons, and faces split between regions.
  std::map<std::int32_t, std::vector<Eigen::Vector3d>> face_points;
  for (const auto& cloud : clouds)
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (cloud.has_label() && cloud.label[i] >= 0 && cloud.points[i].allFinite()) {
        const Eigen::Vector3d p = cloud.world_point(i);
        if (settings.observed_region.isEmpty() || settings.observed_region.contains(p)) face_points[cloud.label[i]].push_back(p);
      }
  double coverage_sum = 0.0;
  for (const auto& face : truth.faces) {
    const auto points = face_points.find(face.id);
    if (!face.steppable || points == face_points.end() || static_cast<int>(points->second.size()) < settings.min_face_points) continue;
    std::size_t total = 0, covered = 0;
    for (const auto& part : observed_face(face, points->second)) {
      for (const auto& sample : samples_of(part, settings.sample_spacing)) {
        ++total;
        covered += std::any_of(pieces.begin(), pieces.end(), [&](const FlatPolygon& piece) {
          return on_polygon(piece, sample, settings.max_face_distance, 1e-9);
        }) ? 1U : 0U;
      }
    }
    if (total == 0) continue;
    ++out.scored_steppable_faces;
    const double coverage = static_cast<double>(covered) / static_cast<double>(total);
    coverage_sum += coverage;
    const auto regions_on_face = std::count_if(matches.begin(), matches.end(), [&](const auto& m) {
      return m.second.majority_face == face.id && std::any_of(regions.regions.begin(), regions.regions.end(),
                                                              [&](const PlanarRegion& r) { return r.id == m.first; });
    });
    if (regions_on_face >= 2) ++out.faces_split;
    out.faces.push_back({face.id, points->second.size(), static_cast<double>(total) * sample_area, coverage,
                         static_cast<int>(regions_on_face)});
  }
  out.mean_steppable_coverage = out.scored_steppable_faces ? coverage_sum / out.scored_steppable_faces : 0.0;
  return out;
}

}  // namespace planemap
