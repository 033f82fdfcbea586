// Local and global city maps (issue 4, step 4): see city_map.hpp for the method.
#include "planemap/city_map.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include <Eigen/Eigenvalues>

#include "common/parallel.hpp"
#include "planemap/atomic_file.hpp"
#include "planemap/error.hpp"
#include "planemap/plane_frame.hpp"
#include "planemap/polygon.hpp"
#include "planemap/state_file.hpp"

namespace planemap {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point start) { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); }

constexpr double kDegToRad = std::numbers::pi / 180.0;

// ---- square cells on a plane frame -------------------------------------------------------------

using CellKey = std::uint64_t;

CellKey cell_key(std::int64_t ix, std::int64_t iy) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ix)) << 32U) | static_cast<std::uint32_t>(iy);
}
CellKey cell_key(const Eigen::Vector2d& q, double side) {
  return cell_key(static_cast<std::int64_t>(std::floor(q.x() / side)), static_cast<std::int64_t>(std::floor(q.y() / side)));
}
std::int32_t key_x(CellKey k) { return static_cast<std::int32_t>(static_cast<std::uint32_t>(k >> 32U)); }
std::int32_t key_y(CellKey k) { return static_cast<std::int32_t>(static_cast<std::uint32_t>(k & 0xffffffffU)); }

struct Cell {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();  // of the 2D points in it [m]
  std::uint32_t count = 0;
};
using CellMap = std::unordered_map<CellKey, Cell>;

// Cell means in key order: the hull's input does not depend on hashing or insertion order.
std::vector<Eigen::Vector2d> cell_means(const CellMap& cells) {
  std::vector<std::pair<CellKey, Eigen::Vector2d>> keyed;
  keyed.reserve(cells.size());
  for (const auto& [key, cell] : cells) keyed.emplace_back(key, cell.sum / static_cast<double>(cell.count));
  std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Eigen::Vector2d> means;
  means.reserve(keyed.size());
  for (const auto& entry : keyed) means.push_back(entry.second);
  return means;
}

// ---- plane sums, relative to an anchor so that map coordinates far from 0 keep their precision ---

struct Sums {
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  std::int64_t count = 0;

  void add(const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p - anchor;
    sum += q;
    outer.noalias() += q * q.transpose();
    ++count;
  }
  // Adds other's points (other may have another anchor): sums of (p - a) shift by d = other.anchor - a.
  void add(const Sums& other) {
    const Eigen::Vector3d d = other.anchor - anchor;
    const double n = static_cast<double>(other.count);
    outer += other.outer + d * other.sum.transpose() + other.sum * d.transpose() + n * d * d.transpose();
    sum += other.sum + n * d;
    count += other.count;
  }
  [[nodiscard]] Eigen::Vector3d centroid() const { return anchor + sum / static_cast<double>(count); }
  // Total-least-squares normal, oriented like @p previous.
  [[nodiscard]] Eigen::Vector3d normal(const Eigen::Vector3d& previous) const {
    const double n = static_cast<double>(count);
    const Eigen::Vector3d mean = sum / n;
    const Eigen::Matrix3d cov = outer / n - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Eigen::Vector3d normal = eig.eigenvectors().col(0).normalized();
    return normal.dot(previous) < 0.0 ? Eigen::Vector3d(-normal) : normal;
  }
};

// ---- one scan's segments, in the map frame -----------------------------------------------------

// One occupied outline cell of a local segment: the mean of its points (on the segment's plane, map
// frame) and how many there are. Fusion and outlines work on these, not on every point.
struct Sample {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  std::uint32_t count = 0;
};

struct LocalSegment {
  bool ground = false;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  std::vector<std::size_t> indices;       // into the scan
  std::vector<Sample> samples;            // its outline cells, in key order
  Sums sums;                              // of its points, map frame
  Eigen::AlignedBox3d box;
  std::int32_t id = -1;                   // global id once fused
};

double cell_side(bool ground, const CityOutlineSettings& s) { return ground ? s.ground_cell_m : s.segment_cell_m; }

// Bins points (map frame) into cells of @p side on @p frame; adds them to @p cells.
void add_points(CellMap& cells, const geometry::PlaneFrame& frame, const std::vector<Sample>& points, double side) {
  for (const Sample& sample : points) {
    const Eigen::Vector2d q = frame.to_2d(sample.p);
    Cell& cell = cells[cell_key(q, side)];
    cell.sum += q * static_cast<double>(sample.count);
    cell.count += sample.count;
  }
}

std::vector<Sample> samples_of(const CellMap& cells, const geometry::PlaneFrame& frame) {
  std::vector<std::pair<CellKey, Sample>> keyed;
  keyed.reserve(cells.size());
  for (const auto& [key, cell] : cells) keyed.push_back({key, Sample{frame.to_3d(cell.sum / static_cast<double>(cell.count)), cell.count}});
  std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Sample> samples;
  samples.reserve(keyed.size());
  for (const auto& entry : keyed) samples.push_back(entry.second);
  return samples;
}

LocalSegment to_local(const PlaneSegment& segment, bool ground, const PointCloud& scan,
                      const Eigen::Isometry3d& T_map_cloud, double side) {
  const Eigen::Vector3d sensor_map = T_map_cloud * (scan.origin + scan.sensor_origin());
  LocalSegment local;
  local.ground = ground;
  local.indices = segment.indices;
  local.normal = (T_map_cloud.linear() * segment.normal).normalized();
  local.centroid = T_map_cloud * (scan.origin + segment.centroid);
  // The contract's normals face the sensor; a segment refitted on a tilted plane's inliers may not.
  if (local.normal.dot(sensor_map - local.centroid) < 0.0) local.normal = -local.normal;
  local.offset = local.normal.dot(local.centroid);
  const geometry::PlaneFrame frame = geometry::make_plane_frame(local.normal, local.offset, local.centroid);
  local.sums.anchor = frame.origin;
  CellMap cells;
  cells.reserve(segment.indices.size() / 4 + 1);
  for (const std::size_t i : segment.indices) {
    const Eigen::Vector3d p = T_map_cloud * scan.world_point(i);
    local.box.extend(p);
    local.sums.add(p);
    const Eigen::Vector2d q = frame.to_2d(p);
    Cell& cell = cells[cell_key(q, side)];
    cell.sum += q;
    ++cell.count;
  }
  local.samples = samples_of(cells, frame);
  return local;
}

// Step 3: planes and Mean Shift segments of every ground_sample_stride-th ground point (the ground's
// planes are few and large; on the street scan, a quarter of the points took this stage from 32 to
// 13 ms at similar load, and the street test still finds every sidewalk face), then
// every other ground point joins the first segment whose plane is within ground_planes epsilon and
// whose cells hold it. Segments steeper than ground.min_normal_z (the foot of a wall that ground
// segmentation took for ground) are dropped: their points stay ground, in no ground segment.
PlaneSegmentation ground_plane_segments(const PointCloud& scan, const std::vector<std::size_t>& ground,
                                      const CityMapConfig& config) {
  std::vector<std::size_t> sample;
  const auto stride = static_cast<std::size_t>(config.ground_sample_stride);
  for (std::size_t k = 0; k < ground.size(); k += stride) sample.push_back(ground[k]);
  PlaneSegmentation segmentation =
      segment_planes(scan.points, extract_planes(scan, sample, config.ground_planes), config.ground_segments);
  std::erase_if(segmentation.segments, [&](const PlaneSegment& seg) {
    return std::abs((scan.sensor_pose.linear().transpose() * seg.normal).z()) < config.ground.min_normal_z;
  });
  if (stride == 1) return segmentation;
  const double side = config.outline.ground_cell_m;
  std::vector<geometry::PlaneFrame> frames;
  std::vector<std::unordered_set<CellKey>> cells(segmentation.segments.size());
  for (std::size_t s = 0; s < segmentation.segments.size(); ++s) {
    const PlaneSegment& seg = segmentation.segments[s];
    frames.push_back(geometry::make_plane_frame(seg.normal, seg.offset, seg.centroid));
    for (const std::size_t i : seg.indices) cells[s].insert(cell_key(frames[s].to_2d(scan.points[i].cast<double>()), side));
  }
  for (std::size_t k = 0; k < ground.size(); ++k) {
    if (k % stride == 0) continue;
    const Eigen::Vector3d p = scan.points[ground[k]].cast<double>();
    for (std::size_t s = 0; s < frames.size(); ++s) {
      if (std::abs(frames[s].signed_distance(p)) > config.ground_planes.inlier_distance) continue;
      if (cells[s].count(cell_key(frames[s].to_2d(p), side)) == 0) continue;
      segmentation.segments[s].indices.push_back(ground[k]);
      break;
    }
  }
  return segmentation;
}

// ---- the global map's segments -----------------------------------------------------------------

struct GlobalSegment {
  std::int32_t id = -1;
  bool ground = false;
  bool alive = true;
  geometry::PlaneFrame frame;              // fixed at creation: the cells' 2D coordinates live here
  CellMap cells;                           // outline cells (side cell_side())
  std::unordered_set<CellKey> coarse;      // squares of merge.max_gap_m, for the proximity test
  Eigen::AlignedBox3d box;
  Sums sums;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};

// Outline polygons (step 4): concave hull of the cell means, then the convex pieces, lifted to 3D.
void add_outline(PlanarRegion& region, const geometry::PlaneFrame& frame, const std::vector<Eigen::Vector2d>& samples,
                 double side, const CityOutlineSettings& s) {
  if (samples.size() < static_cast<std::size_t>(s.min_cells)) return;
  const geometry::ConcaveHullSettings hull_settings{.alpha_radius = s.alpha_cells * side,
                                                    .simplify_tolerance = s.simplify_cells * side};
  const geometry::ConcaveHullResult hull = geometry::compute_concave_hull(samples, hull_settings);
  if (hull.empty()) return;
  geometry::PlanePolygons lifted = geometry::lift_with_convex_pieces(
      frame, hull.boundary(), geometry::ConvexDecompositionSettings{.concavity_tolerance = s.concavity_tolerance_m});
  region.area = lifted.area;
  region.boundary = std::move(lifted.polygon.outer);
  region.holes = std::move(lifted.polygon.holes);
  region.convex_polygons = std::move(lifted.convex_pieces);
}

PlanarRegion region_header(std::int32_t id, bool ground, const Eigen::Vector3d& normal, double offset,
                           const Eigen::Vector3d& centroid, std::int64_t num_points) {
  PlanarRegion region;
  region.id = id;
  region.kind = ground ? "ground" : "plane";
  region.normal = normal;
  region.offset = offset;
  region.centroid = centroid;
  region.num_points = num_points;
  return region;
}

void check_positive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InvalidArgument(std::string("city: ") + name + " must be finite and > 0, got " + std::to_string(value));
  }
}

// Runs a sub-settings' validate() and names the section in its message.
template <typename Settings>
void validate_section(const Settings& settings, const char* section) {
  try {
    settings.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("city: ") + section + ": " + e.what());
  }
}

}  // namespace

void CityMapConfig::validate() const {
  validate_section(ground, "ground");
  validate_section(planes, "planes");
  validate_section(segments, "segments");
  validate_section(ground_planes, "ground_planes");
  validate_section(ground_segments, "ground_segments");
  check_positive(outline.segment_cell_m, "outline.segment_cell_m");
  check_positive(outline.ground_cell_m, "outline.ground_cell_m");
  if (!(outline.alpha_cells > 0.71) || !std::isfinite(outline.alpha_cells)) {
    throw InvalidArgument("city: outline.alpha_cells must be finite and > 0.71 (a full grid needs 1 / sqrt(2)), got " +
                          std::to_string(outline.alpha_cells));
  }
  if (!(outline.simplify_cells >= 0.0) || !std::isfinite(outline.simplify_cells)) {
    throw InvalidArgument("city: outline.simplify_cells must be finite and >= 0, got " + std::to_string(outline.simplify_cells));
  }
  if (!(outline.concavity_tolerance_m >= 0.0) || !std::isfinite(outline.concavity_tolerance_m)) {
    throw InvalidArgument("city: outline.concavity_tolerance_m must be finite and >= 0 [m], got " +
                          std::to_string(outline.concavity_tolerance_m));
  }
  if (outline.min_cells < 3) throw InvalidArgument("city: outline.min_cells must be >= 3, got " + std::to_string(outline.min_cells));
  if (!(merge.max_angle_deg > 0.0 && merge.max_angle_deg < 90.0)) {
    throw InvalidArgument("city: merge.max_angle_deg must be in (0, 90) [deg], got " + std::to_string(merge.max_angle_deg));
  }
  check_positive(merge.max_offset_m, "merge.max_offset_m");
  check_positive(merge.max_gap_m, "merge.max_gap_m");
  if (ground_sample_stride < 1) {
    throw InvalidArgument("city: ground_sample_stride must be >= 1, got " + std::to_string(ground_sample_stride));
  }
  if (num_threads < 0 || num_threads > kMaxThreads) {
    throw InvalidArgument("city: num_threads must be in [0, " + std::to_string(kMaxThreads) + "] (0: all cores), got " +
                          std::to_string(num_threads));
  }
}

struct CityMapper::State {
  CityMapConfig config;
  std::vector<GlobalSegment> segments;           // by id: segments[id].id == id
  std::size_t num_scans = 0;

  std::vector<LocalSegment> local_segments(const PointCloud& scan, const Eigen::Isometry3d& T_map_cloud,
                                           CityScanResult& result);
  void fuse(LocalSegment& local);
  [[nodiscard]] bool touches(const GlobalSegment& g, const LocalSegment& local) const;
  [[nodiscard]] bool matches(const GlobalSegment& g, const LocalSegment& local) const;
  void add_to(GlobalSegment& g, const LocalSegment& local) const;
  void absorb(GlobalSegment& into, GlobalSegment& from) const;
  [[nodiscard]] std::int32_t resolve(std::int32_t id) const;
  [[nodiscard]] RegionsDocument local_document(std::vector<LocalSegment>& locals) const;
};

// Steps 2-3: planes and Mean Shift segments of the non-ground points (kind "plane") and, with their
// own settings, of the ground points (kind "ground"); segments too small for an outline are dropped.
// The two sets are independent: with num_threads >= 2 they are found side by side. Each stage's
// timing is its own work (extraction + Mean Shift for "planes"), so with threads they overlap.
std::vector<LocalSegment> CityMapper::State::local_segments(const PointCloud& scan, const Eigen::Isometry3d& T_map_cloud,
                                                            CityScanResult& result) {
  std::vector<std::size_t> ground_indices(result.ground.ground_indices.begin(), result.ground.ground_indices.end());
  std::vector<std::size_t> other;
  for (const std::size_t i : finite_indices(scan))
    if (result.ground.is_ground[i] == 0) other.push_back(i);
  const int threads = parallel::thread_count(config.num_threads);
  PlaneExtractionResult planes;
  PlaneSegmentation ground_segments;
  double planes_ms = 0.0, ground_planes_ms = 0.0;
  // The extraction is sequential (each plane removes its inliers before the next seed): the ground's
  // planes go beside it, then the Mean Shift of the planes' inliers is split plane by plane.
  parallel::invoke_both(
      threads,
      [&] {
        const auto stage = Clock::now();
        planes = extract_planes(scan, other, config.planes);
        planes_ms = ms_since(stage);
      },
      [&] {
        const auto stage = Clock::now();
        ground_segments = ground_plane_segments(scan, ground_indices, config);
        ground_planes_ms = ms_since(stage);
      });
  const auto stage = Clock::now();
  const PlaneSegmentation plane_segments = segment_planes(scan.points, planes, config.segments, threads);
  result.local.timings_ms["planes"] = planes_ms + ms_since(stage);
  result.local.timings_ms["ground_planes"] = ground_planes_ms;
  // Each segment's cells and sums, in segment order: planes first, then the ground.
  const auto cells_start = Clock::now();
  const std::size_t num_planes = plane_segments.segments.size();
  std::vector<LocalSegment> all(num_planes + ground_segments.segments.size());
  parallel::for_each_index(all.size(), threads, [&](std::size_t k) {
    const bool ground = k >= num_planes;
    const PlaneSegment& segment = ground ? ground_segments.segments[k - num_planes] : plane_segments.segments[k];
    all[k] = to_local(segment, ground, scan, T_map_cloud, cell_side(ground, config.outline));
  });
  std::erase_if(all, [&](const LocalSegment& local) { return local.samples.size() < static_cast<std::size_t>(config.outline.min_cells); });
  result.local.timings_ms["cells"] = ms_since(cells_start);
  return all;
}

// Same surface: normals within max_angle (both face the sensor), the local centroid and 90 % of its
// cells on the global plane within max_offset, and outlines within max_gap (bounding boxes first).
bool CityMapper::State::matches(const GlobalSegment& g, const LocalSegment& local) const {
  const CityMergeSettings& m = config.merge;
  if (!g.alive || g.ground != local.ground) return false;
  if (g.normal.dot(local.normal) < std::cos(m.max_angle_deg * kDegToRad)) return false;
  if (std::abs(g.normal.dot(local.centroid) - g.offset) > m.max_offset_m) return false;
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(m.max_gap_m);
  const Eigen::AlignedBox3d grown(g.box.min() - margin, g.box.max() + margin);
  if (!grown.intersects(local.box)) return false;
  // Most of the local segment must lie on the global plane, not only its centroid: a segment that
  // straddles a kerb (part road, part sidewalk) would otherwise bridge the two.
  std::size_t off_plane = 0;
  for (const Sample& sample : local.samples) off_plane += std::abs(g.normal.dot(sample.p) - g.offset) > m.max_offset_m ? 1 : 0;
  if (static_cast<double>(off_plane) > 0.1 * static_cast<double>(local.samples.size())) return false;
  return touches(g, local);
}

bool CityMapper::State::touches(const GlobalSegment& g, const LocalSegment& local) const {
  const double side = config.merge.max_gap_m;
  std::unordered_set<CellKey> seen;
  for (const Sample& sample : local.samples) {
    const CellKey key = cell_key(g.frame.to_2d(sample.p), side);
    if (!seen.insert(key).second) continue;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        if (g.coarse.count(cell_key(std::int64_t{key_x(key)} + dx, std::int64_t{key_y(key)} + dy)) != 0) return true;
      }
    }
  }
  return false;
}

void CityMapper::State::add_to(GlobalSegment& g, const LocalSegment& local) const {
  add_points(g.cells, g.frame, local.samples, cell_side(g.ground, config.outline));
  for (const Sample& sample : local.samples) g.coarse.insert(cell_key(g.frame.to_2d(sample.p), config.merge.max_gap_m));
  g.sums.add(local.sums);
  g.box.extend(local.box);
  g.centroid = g.sums.centroid();
  g.normal = g.sums.count >= 3 ? g.sums.normal(g.normal) : g.normal;
  g.offset = g.normal.dot(g.centroid);
}

// Moves @p from's cells (their means, re-projected onto into's frame) and sums into @p into.
void CityMapper::State::absorb(GlobalSegment& into, GlobalSegment& from) const {
  const std::vector<Sample> samples = samples_of(from.cells, from.frame);
  add_points(into.cells, into.frame, samples, cell_side(into.ground, config.outline));
  for (const Sample& sample : samples) into.coarse.insert(cell_key(into.frame.to_2d(sample.p), config.merge.max_gap_m));
  into.sums.add(from.sums);
  into.box.extend(from.box);
  into.centroid = into.sums.centroid();
  into.normal = into.sums.normal(into.normal);
  into.offset = into.normal.dot(into.centroid);
  from.alive = false;
  from.cells = CellMap{};
  from.coarse = std::unordered_set<CellKey>{};
  from.id = into.id;  // resolve() follows this link
}

std::int32_t CityMapper::State::resolve(std::int32_t id) const {
  while (id >= 0 && static_cast<std::size_t>(id) < segments.size() && segments[static_cast<std::size_t>(id)].id != id) {
    id = segments[static_cast<std::size_t>(id)].id;
  }
  return id;
}

// Step 5: the local segment joins the oldest matching global segment; every other match merges into
// that one too (the local segment bridges them); without a match it starts a new global segment.
void CityMapper::State::fuse(LocalSegment& local) {
  std::vector<std::size_t> hits;
  for (std::size_t k = 0; k < segments.size(); ++k)
    if (matches(segments[k], local)) hits.push_back(k);
  if (hits.empty()) {
    GlobalSegment g;
    g.id = static_cast<std::int32_t>(segments.size());
    g.ground = local.ground;
    g.frame = geometry::make_plane_frame(local.normal, local.offset, local.centroid);
    g.sums.anchor = g.frame.origin;
    g.normal = local.normal;
    segments.push_back(std::move(g));
    hits.push_back(segments.size() - 1);
  }
  GlobalSegment& target = segments[hits.front()];
  for (std::size_t h = 1; h < hits.size(); ++h) absorb(target, segments[hits[h]]);
  add_to(target, local);
  local.id = target.id;
}

// The local map: one region per global id (pieces of one scan that fused into the same global
// segment are one region), its plane refitted to the scan's points, outline from the scan's cells.
RegionsDocument CityMapper::State::local_document(std::vector<LocalSegment>& locals) const {
  std::map<std::pair<int, std::int32_t>, std::vector<const LocalSegment*>> groups;  // (0 ground / 1 plane, id)
  for (LocalSegment& local : locals) {
    local.id = resolve(local.id);
    groups[{local.ground ? 0 : 1, local.id}].push_back(&local);
  }
  const std::vector<std::pair<std::pair<int, std::int32_t>, std::vector<const LocalSegment*>>> ordered(groups.begin(), groups.end());
  std::vector<PlanarRegion> regions(ordered.size());
  parallel::for_each_index(ordered.size(), parallel::thread_count(config.num_threads), [&](std::size_t g) {
    const auto& [key, members] = ordered[g];
    Sums sums;
    sums.anchor = members.front()->sums.anchor;
    for (const LocalSegment* m : members) sums.add(m->sums);
    const Eigen::Vector3d centroid = sums.centroid();
    const Eigen::Vector3d normal = sums.normal(members.front()->normal);
    PlanarRegion region = region_header(key.second, key.first == 0, normal, normal.dot(centroid), centroid, sums.count);
    const geometry::PlaneFrame frame = geometry::make_plane_frame(normal, region.offset, centroid);
    const double side = cell_side(key.first == 0, config.outline);
    CellMap cells;
    for (const LocalSegment* m : members) add_points(cells, frame, m->samples, side);
    add_outline(region, frame, cell_means(cells), side, config.outline);
    regions[g] = std::move(region);
  });
  RegionsDocument document;
  for (PlanarRegion& region : regions) {
    // No outline (cells in a line, too few cells): not a surface of the local map.
    if (!region.boundary.empty()) document.regions.push_back(std::move(region));
  }
  return document;
}

namespace {

// Labels (-1 or region id): segment points take their region's id; ground points in no ground
// segment take the largest ground region's (every ground point is ground in the local map, the
// paper's unbounded ground); the finite points left are the obstacles.
void label_points(const std::vector<LocalSegment>& locals, const PointCloud& scan, CityScanResult& result) {
  std::unordered_set<std::int32_t> mapped;
  for (const PlanarRegion& region : result.local.regions) mapped.insert(region.id);
  for (const LocalSegment& local : locals) {
    if (mapped.count(local.id) == 0) continue;
    for (const std::size_t i : local.indices) result.labels[i] = local.id;
  }
  std::int32_t main_ground = -1;
  std::int64_t most = 0;
  for (const PlanarRegion& region : result.local.regions) {
    if (region.kind == "ground" && region.num_points > most) main_ground = region.id, most = region.num_points;
  }
  if (main_ground >= 0) {
    for (const std::uint32_t i : result.ground.ground_indices)
      if (result.labels[i] < 0) result.labels[i] = main_ground;
  }
  for (std::size_t i = 0; i < result.labels.size(); ++i)
    if (result.labels[i] < 0 && scan.points[i].allFinite()) result.obstacles.push_back(i);
}

}  // namespace

CityMapper::CityMapper(const CityMapConfig& config) : state_(std::make_unique<State>()) {
  config.validate();
  state_->config = config;
}
CityMapper::~CityMapper() = default;
CityMapper::CityMapper(CityMapper&&) noexcept = default;
CityMapper& CityMapper::operator=(CityMapper&&) noexcept = default;

CityScanResult CityMapper::update(const PointCloud& scan) { return update(scan, scan.sensor_pose); }

CityScanResult CityMapper::update(const PointCloud& scan, const Eigen::Isometry3d& T_map_sensor) {
  scan.check_consistent();
  if (!T_map_sensor.matrix().allFinite()) throw InvalidArgument("city: T_map_sensor has non-finite entries");
  const auto start = Clock::now();
  CityScanResult result;
  result.local.frame = "map";
  result.labels.assign(scan.size(), -1);
  // Fewer than 3 finite points carry no surface: an empty local map, the global map untouched.
  if (scan.count_finite() < 3) {
    result.local.timings_ms["total"] = ms_since(start);
    return result;
  }
  State& s = *state_;
  auto stage = Clock::now();
  result.ground = segment_ground(scan, s.config.ground);
  result.local.timings_ms["ground"] = ms_since(stage);
  const Eigen::Isometry3d T_map_cloud = T_map_sensor * scan.sensor_pose.inverse();
  std::vector<LocalSegment> locals = s.local_segments(scan, T_map_cloud, result);
  stage = Clock::now();
  for (LocalSegment& local : locals) s.fuse(local);
  result.local.timings_ms["merge"] = ms_since(stage);
  stage = Clock::now();
  RegionsDocument document = s.local_document(locals);
  document.timings_ms = std::move(result.local.timings_ms);
  result.local = std::move(document);
  result.local.timings_ms["outlines"] = ms_since(stage);
  label_points(locals, scan, result);
  ++s.num_scans;
  result.local.timings_ms["total"] = ms_since(start);
  return result;
}

RegionsDocument CityMapper::global_map() const {
  const auto start = Clock::now();
  RegionsDocument document;
  document.frame = "map";
  const auto add = [&](bool ground) {
    for (const GlobalSegment& g : state_->segments) {
      if (!g.alive || g.ground != ground || g.cells.size() < static_cast<std::size_t>(state_->config.outline.min_cells)) continue;
      PlanarRegion region = region_header(g.id, g.ground, g.normal, g.offset, g.centroid, g.sums.count);
      // The cells live on the plane of the segment's first scan; the outline goes on its fitted plane.
      const geometry::PlaneFrame frame = geometry::make_plane_frame(g.normal, g.offset, g.centroid);
      std::vector<Eigen::Vector2d> samples = cell_means(g.cells);
      for (auto& q : samples) q = frame.to_2d(g.frame.to_3d(q));
      add_outline(region, frame, samples, cell_side(g.ground, state_->config.outline), state_->config.outline);
      if (!region.boundary.empty()) document.regions.push_back(std::move(region));
    }
  };
  add(true);
  add(false);
  document.timings_ms["outlines"] = ms_since(start);
  return document;
}

std::int32_t CityMapper::current_id(std::int32_t id) const { return state_->resolve(id); }
std::size_t CityMapper::num_scans() const noexcept { return state_->num_scans; }
std::size_t CityMapper::num_segments() const noexcept {
  return static_cast<std::size_t>(std::count_if(state_->segments.begin(), state_->segments.end(),
                                                [](const GlobalSegment& g) { return g.alive; }));
}
const CityMapConfig& CityMapper::config() const noexcept { return state_->config; }

// Node-based hash containers: one node per element (value + next pointer + cached hash) and one
// pointer per bucket.
std::size_t CityMapper::memory_bytes() const noexcept {
  constexpr std::size_t kNodeOverhead = sizeof(void*) + sizeof(std::size_t);
  std::size_t bytes = state_->segments.capacity() * sizeof(GlobalSegment);
  for (const GlobalSegment& g : state_->segments) {
    bytes += g.cells.size() * (sizeof(CellMap::value_type) + kNodeOverhead) + g.cells.bucket_count() * sizeof(void*);
    bytes += g.coarse.size() * (sizeof(CellKey) + kNodeOverhead) + g.coarse.bucket_count() * sizeof(void*);
  }
  return bytes;
}

// ---- saved state --------------------------------------------------------------------------------
// Format (little endian): "planemap-city-state\n", version u32, the configuration fingerprint (5 f64),
// scans u64, segments u64; per segment: id i32, ground u8, alive u8, its frame (normal, offset,
// origin, u, v), box (min, max), sums (anchor, sum, 9 f64 outer, count i64), normal, offset,
// centroid, cells (u64; per cell u64 key, 2 f64 sum, u32 count) and coarse squares (u64; u64 keys),
// both in key order; then "end\n". Vectors are 3 f64.

namespace {

constexpr char kStateMagic[] = "planemap-city-state\n";
constexpr std::uint32_t kStateVersion = 1;
constexpr char kStateEnd[] = "end\n";

// The settings the saved cells and merges depend on: resuming with others would mix two maps.
std::array<double, 5> fingerprint(const CityMapConfig& c) {
  return {c.outline.segment_cell_m, c.outline.ground_cell_m, c.merge.max_gap_m, c.merge.max_angle_deg, c.merge.max_offset_m};
}

template <typename Key, typename Value>
std::vector<std::pair<Key, Value>> sorted_entries(const std::unordered_map<Key, Value>& map) {
  std::vector<std::pair<Key, Value>> entries(map.begin(), map.end());
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return entries;
}

void put_segment(StateWriter& out, const GlobalSegment& g) {
  out.put(g.id);
  out.put(static_cast<std::uint8_t>(g.ground ? 1 : 0));
  out.put(static_cast<std::uint8_t>(g.alive ? 1 : 0));
  out.put_vector(g.frame.normal);
  out.put(g.frame.offset);
  for (const Eigen::Vector3d& v : {g.frame.origin, g.frame.u, g.frame.v, g.box.min(), g.box.max(), g.sums.anchor, g.sums.sum})
    out.put_vector(v);
  for (int i = 0; i < 9; ++i) out.put(g.sums.outer(i));
  out.put(g.sums.count);
  out.put_vector(g.normal);
  out.put(g.offset);
  out.put_vector(g.centroid);
  out.put(static_cast<std::uint64_t>(g.cells.size()));
  for (const auto& [key, cell] : sorted_entries(g.cells)) {
    out.put(key);
    out.put(cell.sum.x());
    out.put(cell.sum.y());
    out.put(cell.count);
  }
  std::vector<CellKey> coarse(g.coarse.begin(), g.coarse.end());
  std::sort(coarse.begin(), coarse.end());
  out.put(static_cast<std::uint64_t>(coarse.size()));
  for (const CellKey key : coarse) out.put(key);
}

GlobalSegment get_segment(StateReader& in, std::size_t index) {
  GlobalSegment g;
  g.id = in.get<std::int32_t>("segment id");
  g.ground = in.get<std::uint8_t>("segment kind") != 0;
  g.alive = in.get<std::uint8_t>("segment kind") != 0;
  // A live segment has its own index as id; a merged one leads to an older segment.
  if (g.alive ? g.id != static_cast<std::int32_t>(index) : (g.id < 0 || static_cast<std::size_t>(g.id) >= index)) {
    throw InputError(in.file(), "segment " + std::to_string(index) + " has the impossible id " + std::to_string(g.id));
  }
  g.frame.normal = in.get_vector("segment frame");
  g.frame.offset = in.get_finite("segment frame");
  g.frame.origin = in.get_vector("segment frame");
  g.frame.u = in.get_vector("segment frame");
  g.frame.v = in.get_vector("segment frame");
  const Eigen::Vector3d box_min = in.get_vector("segment box");
  const Eigen::Vector3d box_max = in.get_vector("segment box");
  g.box = Eigen::AlignedBox3d(box_min, box_max);
  g.sums.anchor = in.get_vector("segment sums");
  g.sums.sum = in.get_vector("segment sums");
  for (int i = 0; i < 9; ++i) g.sums.outer(i) = in.get_finite("segment sums");
  g.sums.count = in.get<std::int64_t>("segment sums");
  g.normal = in.get_vector("segment plane");
  g.offset = in.get_finite("segment plane");
  g.centroid = in.get_vector("segment plane");
  const std::uint64_t cells = in.get_count("segment cells", 1'000'000'000);
  for (std::uint64_t c = 0; c < cells; ++c) {
    const auto key = in.get<CellKey>("segment cells");
    Cell cell;
    cell.sum.x() = in.get_finite("segment cells");
    cell.sum.y() = in.get_finite("segment cells");
    cell.count = in.get<std::uint32_t>("segment cells");
    if (cell.count == 0 || !g.cells.emplace(key, cell).second) throw InputError(in.file(), "an empty or repeated cell in segment " + std::to_string(index));
  }
  const std::uint64_t coarse = in.get_count("segment squares", 1'000'000'000);
  for (std::uint64_t c = 0; c < coarse; ++c) g.coarse.insert(in.get<CellKey>("segment squares"));
  return g;
}

}  // namespace

void CityMapper::save_state(const std::filesystem::path& file) const {
  write_file_atomically(file, [this](std::ostream& out) { save_state(out); });
}

void CityMapper::save_state(std::ostream& stream) const {
  StateWriter out(stream);
  out.put_text(kStateMagic);
  out.put(kStateVersion);
  for (const double v : fingerprint(state_->config)) out.put(v);
  out.put(static_cast<std::uint64_t>(state_->num_scans));
  out.put(static_cast<std::uint64_t>(state_->segments.size()));
  for (const GlobalSegment& g : state_->segments) put_segment(out, g);
  out.put_text(kStateEnd);
}

void CityMapper::load_state(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "cannot open the city map state");
  load_state(in, file);
}

void CityMapper::load_state(std::istream& stream, const std::filesystem::path& name) {
  StateReader in(stream, name, "city map state");
  // Header: magic, version, and the configuration the state was written with.
  in.expect(kStateMagic, "header");
  if (const auto version = in.get<std::uint32_t>("version"); version != kStateVersion) {
    throw InputError(name, "city map state version " + std::to_string(version) + ", this build reads " + std::to_string(kStateVersion));
  }
  for (const double expected : fingerprint(state_->config)) {
    if (in.get<double>("configuration") != expected) {
      throw InputError(name, "written with another city configuration (outline cell sizes or merge settings)");
    }
  }
  const std::uint64_t scans = in.get_count("scan count", 1'000'000'000);
  // Counts are not trusted for allocation: a corrupt count fails on the missing records instead.
  const std::uint64_t count = in.get_count("segments", 100'000'000);
  std::vector<GlobalSegment> segments;
  for (std::size_t k = 0; k < count; ++k) segments.push_back(get_segment(in, k));
  in.expect(kStateEnd, "end marker");
  // Only a complete, valid state replaces the current one.
  state_->num_scans = static_cast<std::size_t>(scans);
  state_->segments = std::move(segments);
}

}  // namespace planemap
