#pragma once
/// @file city_map.hpp
/// @brief Local and global city maps (issue 4, step 4) after "3D City Models: Mapping Approach using
/// LIDAR technology": each scan becomes a local map of ground and bounded plane segments with
/// outline polygons, and the local maps of many scans with poses fuse into one global map in which
/// the segments of the same facade (or road) from different scans are one region.
///
/// Per scan (CityMapper::update):
///  1. ground points (segment_ground(), Sec. III-A; piecewise by default);
///  2. planes of the non-ground points (extract_planes(), Sec. III-B) and their Mean Shift segments
///     (segment_planes(), Sec. IV): kind "plane";
///  3. planes and Mean Shift segments of the ground points with a tighter epsilon, so that the road,
///     each raised sidewalk and each slope of a curved road is its own kind "ground" region (the
///     paper's floor is one plane; a street is not). Ground points in no ground segment take the
///     largest ground segment's id: every ground point is labelled ground;
///  4. outlines: the points of each segment are binned into square cells on its plane; the concave
///     hull (alpha shape) of the cell means is its outline, split into convex pieces (Lien-Amato);
///  5. fusion into the global map (Sec. IV's "global map"): a local segment merges with every global
///     segment of the same kind whose normal, plane offset and outline are close (the thresholds of
///     CityMergeSettings); merged global segments keep the oldest (smallest) id.
/// The obstacles of a scan are its finite points in no region (cars, trees, poles, people).
///
/// Frames: update() takes T_map_sensor; the cloud's points are mapped by
/// T_map_cloud = T_map_sensor * cloud.sensor_pose^-1 (its origin added first). Every region, local
/// and global, is in the map frame. Deterministic: the same scans, poses and settings give the same
/// maps (seeded plane extraction, ordered containers).

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "planemap/concave_hull.hpp"
#include "planemap/convex_decomposition.hpp"
#include "planemap/ground_segmentation.hpp"
#include "planemap/mean_shift.hpp"
#include "planemap/plane_extraction.hpp"
#include "planemap/point_cloud.hpp"
#include "planemap/regions.hpp"

namespace planemap {

/// Outline polygons of the segments (step 4).
/// @note Lengths in metres.
struct CityOutlineSettings {
  /// Cell side on a plane segment's plane [m], > 0: one hull sample per cell, so the hull costs the
  /// same for 100 or 10,000 points on a square metre, and the global map keeps cells, not points.
  double segment_cell_m = 0.25;
  /// Cell side on ground regions [m], > 0 (roads are large and simple: coarser cells suffice).
  double ground_cell_m = 1.0;
  /// Alpha radius of the concave hull in cells, > 0.71 (a full grid of cells needs h / sqrt(2)). 2.5
  /// bridges a missing cell or two (scan-line gaps at range) without closing real openings.
  double alpha_cells = 2.5;
  /// Douglas-Peucker tolerance of the outline in cells, >= 0.
  double simplify_cells = 0.25;
  /// Lien-Amato tau [m], >= 0: notches shallower than this do not split a convex piece.
  double concavity_tolerance_m = 0.1;
  /// Segments with fewer occupied cells get no outline (and no region), >= 3.
  int min_cells = 4;
};

/// When a local segment and a global segment are the same surface (step 5). The paper fuses its
/// local maps into a global one (Sec. IV) without saying when two segments are one; these are ours.
/// @note Angles in degrees, lengths in metres, in the map frame.
struct CityMergeSettings {
  /// Largest angle between their normals [deg], in (0, 90). Normals point toward the sensor, so
  /// the two faces of a thin wall never merge.
  double max_angle_deg = 5.0;
  /// Largest distance of the local segment's centroid from the global segment's plane [m], > 0. Below
  /// the 0.15 m of a kerb (sidewalk over road) and the 0.25 m of a recessed window behind its
  /// facade, above the few cm of pose and range noise.
  double max_offset_m = 0.1;
  /// Outline proximity [m], > 0: they merge when an outline cell of the local segment (the mean of
  /// its points), projected on the global segment's plane, falls in or next to (8-neighbourhood) a
  /// square of this side holding a cell of the global segment: outlines that overlap or come within
  /// this much of each other
  /// always merge, up to twice this sometimes. 2 m bridges a door (1.6 m in the simulated street):
  /// an HDL-64E's top laser (+2 deg) sees the wall above a door only from 25 m away, so from nearby
  /// a door cuts a facade in two (Mean Shift, 1 m bandwidth, rightly splits that one scan).
  double max_gap_m = 2.0;
};

/// Every parameter of the city map.
/// @note Units as in each member's struct: metres, degrees; point counts are counts.
struct CityMapConfig {
  GroundSegmentationSettings ground;          ///< Step 1.
  PlaneExtractionSettings planes;             ///< Step 2 (Table III).
  SegmentationSettings segments;              ///< Step 2 (Mean Shift, bandwidth 1 m).
  /// Step 3: epsilon 5 cm separates the road from a 15 cm kerb-high sidewalk; 200 inliers.
  PlaneExtractionSettings ground_planes{.num_neighbors = 30, .inlier_distance = 0.05, .min_inliers = 200,
                                        .min_remaining = 200, .max_consecutive_failures = 50, .max_seed_rms = 0.03,
                                        .refine_iterations = 2, .seed = 0};
  /// Step 3: ground pieces split only by gaps over 2 m (ground is scanned more sparsely far away).
  SegmentationSettings ground_segments{.mean_shift = {.bandwidth = 2.0}, .min_segment_points = 50};
  /// Step 3 runs on every this-many-th ground point (>= 1; 1: all); the others then join the segment
  /// whose plane (within ground_planes.inlier_distance) and cells hold them.
  int ground_sample_stride = 4;
  CityOutlineSettings outline;                ///< Step 4.
  CityMergeSettings merge;                    ///< Step 5.
  /// Threads of one update: the planes of the non-ground and of the ground points are found side
  /// by side, the segments' cells and outlines in parallel. 1 (the default): the caller's thread
  /// only; 0: all cores; at most kMaxThreads. The result is the same for every value.
  int num_threads = 1;
  static constexpr int kMaxThreads = 256;

  /// @throws InvalidArgument naming the first out-of-range parameter ("city: merge.max_angle_deg ...").
  void validate() const;
};

/// The local map of one scan.
struct CityScanResult {
  /// Its ground (kind "ground", largest first) and plane segments (kind "plane") in the map frame,
  /// each with its id in the global map (after this scan's merges), plane, outline and convex
  /// pieces; timings_ms per stage: ground, planes, ground_planes, cells, outlines, merge, total
  /// (with num_threads >= 2, planes and ground_planes run side by side: their sum exceeds the total).
  RegionsDocument local;
  std::vector<std::int32_t> labels;     ///< Per input point: -1 unassigned, else the region id.
  std::vector<std::size_t> obstacles;   ///< Finite points in no region (ascending).
  GroundSegmentation ground;            ///< Step 1 as it ran.
};

/// Builds the global city map scan by scan. Not thread-safe: one mapper per thread.
class CityMapper {
 public:
  /// @throws InvalidArgument for bad settings (CityMapConfig::validate()).
  explicit CityMapper(const CityMapConfig& config = {});
  ~CityMapper();
  CityMapper(CityMapper&&) noexcept;
  CityMapper& operator=(CityMapper&&) noexcept;
  CityMapper(const CityMapper&) = delete;
  CityMapper& operator=(const CityMapper&) = delete;

  /// Adds one scan taken at @p T_map_sensor and returns its local map.
  /// @note An empty cloud, or one without finite points, returns an empty local map (labels all
  ///       -1) and leaves the global map as it is.
  /// @throws InvalidArgument for an inconsistent cloud or a non-finite pose.
  [[nodiscard]] CityScanResult update(const PointCloud& scan, const Eigen::Isometry3d& T_map_sensor);
  /// As above with T_map_sensor = scan.sensor_pose: the map frame is the cloud's frame.
  [[nodiscard]] CityScanResult update(const PointCloud& scan);

  /// The global map: every global segment with at least outline.min_cells cells, ground first,
  /// by id, each with its outline and convex pieces recomputed from all its cells (frame "map").
  /// timings_ms: "outlines" for this call.
  [[nodiscard]] RegionsDocument global_map() const;

  /// The id that @p id now has: ids of global segments merged into an older one lead to its id.
  /// Unknown ids are returned as they are.
  [[nodiscard]] std::int32_t current_id(std::int32_t id) const;

  [[nodiscard]] std::size_t num_scans() const noexcept;
  /// Global segments alive now (merged ones not counted).
  [[nodiscard]] std::size_t num_segments() const noexcept;
  /// Bytes held by the global map's segments and cells (containers' element storage, estimated
  /// from their sizes and capacities; no allocator overhead).
  [[nodiscard]] std::size_t memory_bytes() const noexcept;
  [[nodiscard]] const CityMapConfig& config() const noexcept;

  /// Saves the global map (every segment with its cells and plane sums, merged ids included) and
  /// the scan count, so that a long run can be resumed with load_state() and end exactly as an
  /// uninterrupted run. The file is written atomically.
  /// @throws OutputError naming the file when it cannot be written.
  void save_state(const std::filesystem::path& file) const;
  /// As above, appended to @p out (a caller that saves more beside the map, like the CLI).
  void save_state(std::ostream& out) const;
  /// Restores a save_state() file written with the same cell sizes and merge settings.
  /// @throws InputError naming the file when it is truncated, malformed or from another
  ///         configuration; the mapper is then unchanged.
  void load_state(const std::filesystem::path& file);
  /// As above, from @p in; @p name is the file named in errors.
  void load_state(std::istream& in, const std::filesystem::path& name);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// Writes the regions' convex pieces (or their outlines when they have none) as a Wavefront OBJ
/// city model, one object ("o region_<id>_<kind>") per region, atomically. @throws OutputError.
void write_regions_obj(const std::filesystem::path& file, const RegionsDocument& document);

}  // namespace planemap
