// Probabilistic occupancy map with surface statistics: the paper's Sec. III-B ("Octree
// Construction"), Eq. (1) in log-odds form, the miss updates of Fig. 5 and the near-miss filter of Fig. 6.
#include "planemap/occupancy_map.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>

#include "common/flat_table.hpp"
#include "map/map_storage.hpp"
#include "map/ray_cast.hpp"
#include "planemap/error.hpp"

namespace planemap {

using map_internal::Block;
using map_internal::BlockTable;
using map_internal::Mask;
using map_internal::MapStorage;
using map_internal::Surface;

namespace {

constexpr double kMaxKey = 1073741824.0;  // 2^30 cells: keys and DDA steps stay inside int32

std::string fmt(double value) { return std::to_string(value); }

void require(bool ok, const std::string& message) {
  if (!ok) throw InvalidArgument("OccupancyMapConfig." + message);
}

bool in_open_unit(double p) { return p > 0.0 && p < 1.0; }

// Keeps the block of the last cell: consecutive cells of a ray or a scan line share blocks, so the
// hash is probed only when a ray or a scan line leaves the block for one that is not a face
// neighbour, or for a face neighbour not yet linked. Marks each block it hands out as part of the scan.
class BlockCursor {
 public:
  BlockCursor(BlockTable& table, std::vector<std::uint32_t>& touched) : table_(table), touched_(touched) {}

  Block& at(const Eigen::Vector3i& key) {
    const Eigen::Vector3i coord = map_internal::block_of(key);
    if (block_ != nullptr) {
      if (coord == block_->coord) return *block_;
      // A scan line's next point mostly lies in the same block or across one of its faces.
      const Eigen::Vector3i step = coord - block_->coord;
      if (step.cwiseAbs().sum() == 1) {
        const int dim = step.x() != 0 ? 0 : (step.y() != 0 ? 1 : 2);
        return cross_face(dim, coord[dim]);
      }
    }
    return enter(*table_.blocks[table_.find_or_create(coord)]);
  }

  /// The block of @p key, one DDA step along @p dim after the previous cell.
  Block& after_step(const Eigen::Vector3i& key, int dim) {
    const int coord = key[dim] >> map_internal::kBlockBits;
    if (coord == block_->coord[dim]) return *block_;
    return cross_face(dim, coord);
  }

 private:
  // The face neighbour of the current block at block coordinate @p coord along @p dim.
  Block& cross_face(int dim, int coord) {
    const int side = 2 * dim + (coord > block_->coord[dim] ? 1 : 0);
    Block* next = block_->neighbor[static_cast<std::size_t>(side)];
    if (next == nullptr) {  // first crossing of this face: link both ways
      Eigen::Vector3i neighbor_coord = block_->coord;
      neighbor_coord[dim] = coord;
      next = table_.blocks[table_.find_or_create(neighbor_coord)];
      block_->neighbor[static_cast<std::size_t>(side)] = next;
      next->neighbor[static_cast<std::size_t>(side ^ 1)] = block_;
    }
    return enter(*next);
  }

  Block& enter(Block& block) {
    block_ = &block;
    if (!block.in_scan) {
      block.in_scan = true;
      touched_.push_back(block.index);
    }
    return block;
  }

  BlockTable& table_;
  std::vector<std::uint32_t>& touched_;
  Block* block_ = nullptr;
};

const Block* find_block(const BlockTable& table, const Eigen::Vector3i& key) noexcept {
  const std::uint32_t index = table.find(map_internal::block_of(key));
  return index == map_internal::kNone ? nullptr : table.blocks[index];
}

const Surface* find_surface(const map_internal::SurfacePool& surfaces, const Block& block, int cell) noexcept {
  const std::uint32_t index = block.surface_id(cell);
  return index == map_internal::kNone ? nullptr : &surfaces[index];
}

}  // namespace

// ---- configuration --------------------------------------------------------------------------
void OccupancyMapConfig::validate() const {
  require(std::isfinite(resolution) && resolution > 0.0, "resolution must be > 0 and finite [m], got " + fmt(resolution));
  require(resolution >= 1e-4 && resolution <= 100.0, "resolution must be in [1e-4, 100] m, got " + fmt(resolution));
  require(!std::isnan(max_range) && max_range > 0.0, "max_range must be > 0 [m] (infinity: unlimited), got " + fmt(max_range));
  require(prob_hit > 0.5 && prob_hit < 1.0, "prob_hit must be in (0.5, 1), got " + fmt(prob_hit));
  require(prob_miss > 0.0 && prob_miss < 0.5, "prob_miss must be in (0, 0.5), got " + fmt(prob_miss));
  require(prob_near_miss >= prob_miss && prob_near_miss <= 0.5,
          "prob_near_miss must be in [prob_miss, 0.5] = [" + fmt(prob_miss) + ", 0.5], got " + fmt(prob_near_miss));
  require(std::isfinite(near_miss_radius) && near_miss_radius >= 0.0,
          "near_miss_radius must be >= 0 and finite [m], got " + fmt(near_miss_radius));
  require(in_open_unit(occupancy_threshold), "occupancy_threshold must be in (0, 1), got " + fmt(occupancy_threshold));
  require(clamp_min > 0.0 && clamp_min < occupancy_threshold,
          "clamp_min must be in (0, occupancy_threshold = " + fmt(occupancy_threshold) + "), got " + fmt(clamp_min));
  require(clamp_max > occupancy_threshold && clamp_max < 1.0,
          "clamp_max must be in (occupancy_threshold = " + fmt(occupancy_threshold) + ", 1), got " + fmt(clamp_max));
  require(std::isfinite(ransac_inlier_distance) && ransac_inlier_distance > 0.0,
          "ransac_inlier_distance must be > 0 and finite [m], got " + fmt(ransac_inlier_distance));
  require(reservoir_size >= 3 && reservoir_size <= kMaxReservoir,
          "reservoir_size must be in [3, " + std::to_string(kMaxReservoir) + "], got " + std::to_string(reservoir_size));
}

float probability_to_log_odds(double probability) noexcept {
  return static_cast<float>(std::log(probability / (1.0 - probability)));
}

double log_odds_to_probability(double log_odds) noexcept { return 1.0 - 1.0 / (1.0 + std::exp(log_odds)); }

// ---- construction ---------------------------------------------------------------------------
OccupancyMap::OccupancyMap(const OccupancyMapConfig& config) : storage_(std::make_unique<MapStorage>()) {
  config.validate();
  MapStorage& s = *storage_;
  s.config = config;
  s.inv_resolution = 1.0 / config.resolution;
  s.l_hit = probability_to_log_odds(config.prob_hit);
  s.l_miss = probability_to_log_odds(config.prob_miss);
  s.l_near_miss = probability_to_log_odds(config.prob_near_miss);
  s.l_min = probability_to_log_odds(config.clamp_min);
  s.l_max = probability_to_log_odds(config.clamp_max);
  s.l_threshold = probability_to_log_odds(config.occupancy_threshold);
  s.surface_params = map_internal::SurfaceParams::from(config);
  s.rng.state = config.seed;
}

OccupancyMap::~OccupancyMap() = default;
OccupancyMap::OccupancyMap(OccupancyMap&&) noexcept = default;
OccupancyMap& OccupancyMap::operator=(OccupancyMap&&) noexcept = default;

void OccupancyMap::clear() {
  MapStorage& s = *storage_;
  s.table.clear();
  s.surfaces.clear();
  s.num_known = 0;
  s.num_occupied = 0;
  s.num_scans = 0;
}

// ---- insertion ------------------------------------------------------------------------------
namespace {

// Surface record of a cell, created when absent (the node starts keeping point statistics).
std::uint32_t surface_of(MapStorage& s, Block& block, int cell) {
  const std::uint32_t existing = block.surface_id(cell);
  if (existing != map_internal::kNone) return existing;
  const std::uint32_t index = s.surfaces.allocate();
  block.add_surface_id(cell, index);
  return index;
}

void release_surface(MapStorage& s, Block& block, int cell) {
  const std::uint32_t index = block.surface_id(cell);
  if (index == map_internal::kNone) return;
  s.surfaces.release(index);
  block.remove_surface_id(cell);
}

// Step 0: reject what cannot be addressed before anything is modified.
void check_scan(std::span<const Eigen::Vector3f> points, const Eigen::Vector3f& origin, double inv_resolution) {
  auto addressable = [&](const Eigen::Vector3f& p) {
    return (p.cast<double>().cwiseAbs() * inv_resolution).maxCoeff() < kMaxKey;
  };
  if (!origin.allFinite() || !addressable(origin)) {
    throw InvalidArgument("OccupancyMap::insert: sensor origin (" + fmt(origin.x()) + ", " + fmt(origin.y()) + ", " +
                          fmt(origin.z()) + ") is not finite or outside the addressable range");
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].allFinite() && !addressable(points[i])) {
      throw InvalidArgument("OccupancyMap::insert: point " + std::to_string(i) +
                            " is outside the map's addressable range (2^30 cells from the map origin); "
                            "re-centre the cloud with T_map_cloud");
    }
  }
}

// Step 1: hits. The cell holding each point within max range is marked as hit (updated once per scan,
// like OctoMap's insertPointCloud) and the point joins the node's statistics and reservoir.
void mark_hits(MapStorage& s, std::span<const Eigen::Vector3f> points, const Eigen::Vector3f& origin,
               InsertStats& stats) {
  BlockCursor cursor(s.table, s.touched);
  for (const Eigen::Vector3f& p : points) {
    if (!p.allFinite()) {
      ++stats.invalid;
      continue;
    }
    const double range = map_internal::octomath_norm(p - origin);
    if (range > s.config.max_range) {
      ++stats.beyond_range;
      continue;
    }
    ++stats.hits;
    const Eigen::Vector3i key = map_internal::key_of_point(p, s.inv_resolution);
    Block& block = cursor.at(key);
    const int cell = map_internal::cell_of(key);
    const std::uint32_t index = surface_of(s, block, cell);
    if (!map_internal::test_bit(block.scan_hit, cell)) {  // first point of this cell in this scan
      map_internal::set_bit(block.scan_hit, cell);
      s.scan_surfaces.push_back(index);
      if (s.config.discretize) {
        s.ray_ends.push_back(((key.cast<double>().array() + 0.5) * s.config.resolution).cast<float>());
      }
    }
    const Eigen::Vector3d center = (key.cast<double>().array() + 0.5) * s.config.resolution;
    const Eigen::Vector3f to_sensor = range > 0.0 ? Eigen::Vector3f((origin - p) / static_cast<float>(range))
                                                  : Eigen::Vector3f::Zero();
    map_internal::add_point(s.surfaces[index], p.cast<double>() - center, to_sensor, s.surface_params);
  }
}

// Step 2: free space. Every cell a ray crosses before its end cell is marked free; cells within
// near_miss_radius of the ray's hit are marked near (the near-miss filter, Fig. 6).
void cast_one_ray(MapStorage& s, BlockCursor& cursor, const Eigen::Vector3f& origin,
                         const Eigen::Vector3i& key_origin, const Eigen::Vector3f& end, bool is_hit) {
  const Eigen::Vector3i key_end = map_internal::key_of_point(end, s.inv_resolution);
  const double radius = is_hit ? s.config.near_miss_radius : 0.0;
  const double half_diagonal = 0.8660254037844386 * s.config.resolution;
  const double near_start = map_internal::octomath_norm(end - origin) - radius - half_diagonal;
  const Eigen::Vector3d end_d = end.cast<double>();
  map_internal::walk_ray(origin, end, key_origin, key_end, s.config.resolution,
                         [&](const Eigen::Vector3i& key, double t_enter, auto dim) {
                           constexpr int kDim = decltype(dim)::value;
                           Block& block = [&]() -> Block& {
                             if constexpr (kDim < 0) return cursor.at(key);
                             else return cursor.after_step(key, kDim);
                           }();
                           const int cell = map_internal::cell_of(key);
                           map_internal::set_bit(block.scan_free, cell);
                           if (radius <= 0.0 || t_enter < near_start) return;
                           const Eigen::Vector3d center = (key.cast<double>().array() + 0.5) * s.config.resolution;
                           if ((center - end_d).squaredNorm() <= radius * radius) {
                             map_internal::set_bit(block.scan_near, cell);
                           }
                         });
}

void cast_rays(MapStorage& s, std::span<const Eigen::Vector3f> points, const Eigen::Vector3f& origin) {
  BlockCursor cursor(s.table, s.touched);
  const Eigen::Vector3i key_origin = map_internal::key_of_point(origin, s.inv_resolution);
  if (s.config.discretize) {
    for (const Eigen::Vector3f& end : s.ray_ends) cast_one_ray(s, cursor, origin, key_origin, end, true);
  }
  for (const Eigen::Vector3f& p : points) {
    if (!p.allFinite()) continue;
    const bool is_hit = map_internal::octomath_norm(p - origin) <= s.config.max_range;
    if (s.config.discretize && is_hit) continue;  // cast above, once per end cell
    const Eigen::Vector3f end = is_hit ? p : map_internal::cut_ray(origin, p, s.config.max_range);
    cast_one_ray(s, cursor, origin, key_origin, end, is_hit);
  }
}

// A cell's log-odds after one update by @p delta from @p before (0: the prior P(n) = 0.5), clamped: Eq. (1).
float updated_log_odds(const MapStorage& s, float before, float delta) { return std::clamp(before + delta, s.l_min, s.l_max); }

// Sets @p cell's occupied bit to @p occupied, keeping the map's count.
void set_occupied(MapStorage& s, Block& block, int cell, bool occupied) {
  if (occupied == map_internal::test_bit(block.occupied, cell)) return;
  if (occupied) {
    map_internal::set_bit(block.occupied, cell);
    ++s.num_occupied;
  } else {
    map_internal::clear_bit(block.occupied, cell);
    --s.num_occupied;
  }
}

// One clamped log-odds update of a cell (Eq. 1); keeps the occupied mask and the counters current.
void update_cell(MapStorage& s, Block& block, int cell, float delta) {
  float value = 0.0F;  // prior P(n) = 0.5
  bool only_known = false;
  if (map_internal::test_bit(block.known, cell)) {
    value = block.log_odds.get(cell);
  } else {
    only_known = !block.any_known;
    block.any_known = true;
    map_internal::set_bit(block.known, cell);
    ++s.num_known;
  }
  value = updated_log_odds(s, value, delta);
  block.log_odds.set(cell, value, only_known);
  set_occupied(s, block, cell, value >= s.l_threshold);
}

// Step 3's three updates of a block: its hit cells by l_hit, its near-miss cells by l_near_miss, the
// other free cells by l_miss.
struct BlockUpdate {
  Mask cells;
  float delta;
};
using BlockUpdates = std::array<BlockUpdate, 3>;

// The updates of a block whose known cells share one value u: a cell's new value depends only on
// which update it gets and whether it was known (u or the prior), so the block takes at most seven
// values, computed once each, and is written group by group with mask operations.
void update_uniform_block(MapStorage& s, Block& block, const BlockUpdates& updates) {
  const float u = block.log_odds.get(0);  // uniform: any cell's value, meaningful where known
  struct Group {
    Mask cells;
    float value;
  };
  std::array<Group, 7> groups;
  std::size_t num_groups = 0;
  Mask untouched = block.known;
  for (const BlockUpdate& update : updates) {
    Group& known = groups[num_groups++];
    Group& unknown = groups[num_groups++];
    for (std::size_t w = 0; w < known.cells.size(); ++w) {
      known.cells[w] = update.cells[w] & block.known[w];
      unknown.cells[w] = update.cells[w] & ~block.known[w];
      untouched[w] &= ~update.cells[w];
    }
    known.value = updated_log_odds(s, u, update.delta);
    unknown.value = updated_log_odds(s, 0.0F, update.delta);  // prior P(n) = 0.5
  }
  groups[num_groups++] = {untouched, u};
  // The distinct values the block's known cells hold afterwards.
  std::array<float, 7> distinct{};
  std::size_t num_distinct = 0;
  const auto entry_of = [&](float value) {
    return static_cast<std::size_t>(std::find(distinct.begin(), distinct.begin() + static_cast<std::ptrdiff_t>(num_distinct), value) -
                                    distinct.begin());
  };
  for (std::size_t g = 0; g < num_groups; ++g) {
    if (map_internal::count_bits(groups[g].cells) > 0 && entry_of(groups[g].value) == num_distinct) distinct[num_distinct++] = groups[g].value;
  }
  if (num_distinct == 1) {
    block.log_odds.set_uniform(distinct.front());
  } else if (num_distinct > 1) {
    block.log_odds.make_palette(distinct.data(), num_distinct);  // every cell at entry 0
    for (std::size_t g = 0; g < num_groups; ++g) {
      const std::size_t e = entry_of(groups[g].value);
      if (e == 0 || e == num_distinct) continue;  // entry 0 already, or an empty group
      map_internal::for_each_bit(groups[g].cells, [&](int cell) { block.log_odds.set_entry(cell, static_cast<std::uint8_t>(e)); });
    }
  }
  // The occupied mask and the counts, group by group.
  Mask occupied = block.occupied;
  for (std::size_t g = 0; g + 1 < num_groups; ++g) {
    const bool is_occupied = groups[g].value >= s.l_threshold;
    for (std::size_t w = 0; w < occupied.size(); ++w) {
      occupied[w] = is_occupied ? (occupied[w] | groups[g].cells[w]) : (occupied[w] & ~groups[g].cells[w]);
    }
  }
  s.num_occupied += static_cast<std::size_t>(map_internal::count_bits(occupied));
  s.num_occupied -= static_cast<std::size_t>(map_internal::count_bits(block.occupied));
  block.occupied = occupied;
  for (std::size_t g = 1; g < num_groups; g += 2) {  // the unknown groups become known
    s.num_known += static_cast<std::size_t>(map_internal::count_bits(groups[g].cells));
    for (std::size_t w = 0; w < block.known.size(); ++w) block.known[w] |= groups[g].cells[w];
  }
  block.any_known = block.any_known || map_internal::count_bits(block.known) > 0;
}

// Whether update_palette_block() can take @p values: each (entry or the prior, update) pair may add
// an entry, at most 3 (P + 1) to the P there are, and the palette holds kMaxPalette.
bool palette_has_room(const map_internal::CellValues& values) {
  return values.is_palette() && values.num_entries() + 3 * (values.num_entries() + 1) <= map_internal::CellValues::kMaxPalette;
}

// The updates of a palette block: the cells at one entry that get one update all get the same new
// value, so the palette is searched once per (entry, update), not per cell. @pre palette_has_room().
void update_palette_block(MapStorage& s, Block& block, const BlockUpdates& updates) {
  map_internal::CellValues& values = block.log_odds;
  const std::size_t prior_slot = values.num_entries();  // old entries lie below it (each cell is updated once)
  std::array<std::array<std::int16_t, 65>, 3> new_entry;  // per update, per old entry (or the prior): the new one
  for (auto& memo : new_entry) memo.fill(-1);
  for (std::size_t k = 0; k < updates.size(); ++k) {
    map_internal::for_each_bit(updates[k].cells, [&](int cell) {
      const bool known = map_internal::test_bit(block.known, cell);
      const std::size_t slot = known ? values.entry(cell) : prior_slot;
      std::int16_t& e = new_entry[k][slot];
      if (e < 0) {
        const float before = known ? values.entry_value(slot) : 0.0F;  // prior P(n) = 0.5
        e = static_cast<std::int16_t>(values.find_or_add_entry(updated_log_odds(s, before, updates[k].delta)));
      }
      values.set_entry(cell, static_cast<std::uint8_t>(e));
      if (!known) {
        map_internal::set_bit(block.known, cell);
        ++s.num_known;
      }
      set_occupied(s, block, cell, values.entry_value(static_cast<std::size_t>(e)) >= s.l_threshold);
    });
  }
  block.any_known = true;
}

// Step 3: apply the marks of one block: one hit update per hit cell, one (near-)miss per free cell.
void apply_block(MapStorage& s, Block& block, InsertStats& stats) {
  BlockUpdates updates{BlockUpdate{block.scan_hit, s.l_hit}, BlockUpdate{{}, s.l_near_miss}, BlockUpdate{{}, s.l_miss}};
  Mask free{};
  for (int w = 0; w < map_internal::kMaskWords; ++w) {
    const auto i = static_cast<std::size_t>(w);
    free[i] = block.scan_free[i] & ~block.scan_hit[i];
    updates[1].cells[i] = free[i] & block.scan_near[i];
    updates[2].cells[i] = free[i] & ~block.scan_near[i];
  }
  if (block.log_odds.is_uniform()) {
    update_uniform_block(s, block, updates);
  } else if (palette_has_room(block.log_odds)) {
    update_palette_block(s, block, updates);
  } else {  // dense, or a palette of over 63 values: cell by cell
    for (const BlockUpdate& update : updates) map_internal::for_each_bit(update.cells, [&](int cell) { update_cell(s, block, cell, update.delta); });
  }
  // a node that is no longer occupied forgets its points (a removed object leaves no stale surface)
  Mask released{};
  for (int w = 0; w < map_internal::kMaskWords; ++w) {
    const auto i = static_cast<std::size_t>(w);
    released[i] = free[i] & block.has_surface[i] & ~block.occupied[i];
  }
  map_internal::for_each_bit(released, [&](int cell) { release_surface(s, block, cell); });
  block.log_odds.compact(block.known);
  stats.hit_cells += static_cast<std::size_t>(map_internal::count_bits(block.scan_hit));
  stats.free_cells += static_cast<std::size_t>(map_internal::count_bits(free));
  stats.near_miss_cells += static_cast<std::size_t>(map_internal::count_bits(updates[1].cells));
  block.scan_hit = Mask{};
  block.scan_free = Mask{};
  block.scan_near = Mask{};
  block.in_scan = false;
}

// Step 4: one RANSAC iteration per node that received points (Sec. III-B), in scan order; the
// records are prefetched a few nodes ahead because they are scattered over the pool.
void update_normals(MapStorage& s) {
  if (s.config.normal_mode != NormalMode::kRansac) return;
  constexpr std::size_t kAhead = 8;
  const std::size_t n = s.scan_surfaces.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (i + kAhead < n) {
      const auto* ahead = reinterpret_cast<const char*>(&s.surfaces[s.scan_surfaces[i + kAhead]]);
      for (std::size_t line = 0; line < sizeof(Surface); line += 64) __builtin_prefetch(ahead + line);
    }
    map_internal::ransac_update(s.surfaces[s.scan_surfaces[i]], s.surface_params, s.rng);
  }
}

}  // namespace

InsertStats OccupancyMap::insert(std::span<const Eigen::Vector3f> points_map, const Eigen::Vector3f& sensor_origin_map) {
  InsertStats stats;
  if (points_map.empty()) return stats;
  MapStorage& s = *storage_;
  check_scan(points_map, sensor_origin_map, s.inv_resolution);
  s.touched.clear();
  s.ray_ends.clear();
  s.scan_surfaces.clear();
  mark_hits(s, points_map, sensor_origin_map, stats);
  if (s.config.cast_rays) cast_rays(s, points_map, sensor_origin_map);
  // The touched blocks lie scattered over the block chunks: each block's records are prefetched
  // two blocks ahead, and its palette one ahead (its pointer is in the block, prefetched by then).
  const std::size_t num_touched = s.touched.size();
  for (std::size_t i = 0; i < num_touched; ++i) {
    if (i + 2 < num_touched) {
      const auto* ahead = reinterpret_cast<const char*>(s.table.blocks[s.touched[i + 2]]);
      for (std::size_t line = 0; line < sizeof(Block); line += 64) __builtin_prefetch(ahead + line);
    }
    if (i + 1 < num_touched) s.table.blocks[s.touched[i + 1]]->log_odds.prefetch();
    apply_block(s, *s.table.blocks[s.touched[i]], stats);
  }
  update_normals(s);
  s.touched.clear();
  ++s.num_scans;
  return stats;
}

InsertStats OccupancyMap::insert(const PointCloud& cloud, const Eigen::Isometry3d& T_map_cloud) {
  if (cloud.empty()) return {};
  MapStorage& s = *storage_;
  s.points.resize(cloud.size());
  const Eigen::Isometry3d T = T_map_cloud * Eigen::Translation3d(cloud.origin);
  for (std::size_t i = 0; i < cloud.size(); ++i) s.points[i] = (T * cloud.points[i].cast<double>()).cast<float>();
  const Eigen::Vector3f sensor = (T * cloud.sensor_origin()).cast<float>();
  return insert(std::span<const Eigen::Vector3f>(s.points), sensor);
}

// ---- queries --------------------------------------------------------------------------------
const OccupancyMapConfig& OccupancyMap::config() const noexcept { return storage_->config; }
double OccupancyMap::resolution() const noexcept { return storage_->config.resolution; }

Eigen::Vector3i OccupancyMap::key_at(const Eigen::Vector3d& point_map) const noexcept {
  return (point_map * storage_->inv_resolution).array().floor().cast<int>();
}

Eigen::Vector3d OccupancyMap::cell_center(const Eigen::Vector3i& key) const noexcept {
  return (key.cast<double>().array() + 0.5) * storage_->config.resolution;
}

CellState OccupancyMap::state(const Eigen::Vector3i& key) const noexcept {
  const Block* block = find_block(storage_->table, key);
  const int cell = map_internal::cell_of(key);
  if (block == nullptr || !map_internal::test_bit(block->known, cell)) return CellState::kUnknown;
  return map_internal::test_bit(block->occupied, cell) ? CellState::kOccupied : CellState::kFree;
}

std::optional<float> OccupancyMap::log_odds(const Eigen::Vector3i& key) const noexcept {
  const Block* block = find_block(storage_->table, key);
  const int cell = map_internal::cell_of(key);
  if (block == nullptr || !map_internal::test_bit(block->known, cell)) return std::nullopt;
  return block->log_odds.get(cell);
}

std::optional<double> OccupancyMap::probability(const Eigen::Vector3i& key) const noexcept {
  const auto value = log_odds(key);
  if (!value) return std::nullopt;
  return log_odds_to_probability(*value);
}

namespace {

// What a known cell holds, from its block: the occupancy and, with points, the surface statistics.
MapNode make_node(const MapStorage& s, const Block& block, int cell, const Eigen::Vector3i& key) {
  MapNode node;
  node.key = key;
  node.center = (key.cast<double>().array() + 0.5) * s.config.resolution;  // as cell_center()
  node.log_odds = block.log_odds.get(cell);
  node.probability = log_odds_to_probability(node.log_odds);
  node.occupied = map_internal::test_bit(block.occupied, cell);
  const Surface* surface = find_surface(s.surfaces, block, cell);
  if (surface == nullptr || surface->all.count == 0) return node;
  node.point_count = surface->all.count;
  node.mean = node.center + surface->all.mean();
  node.covariance = surface->all.covariance();
  node.normal = map_internal::node_normal(*surface, s.config.normal_mode);
  node.surface_variance = map_internal::surface_variance(*surface);
  node.plane_inliers = surface->plane_inliers;
  if (surface->view_sum.squaredNorm() > 0.0F) node.view_direction = surface->view_sum.cast<double>().normalized();
  return node;
}

}  // namespace

std::optional<MapNode> OccupancyMap::node(const Eigen::Vector3i& key) const {
  const MapStorage& s = *storage_;
  const Block* block = find_block(s.table, key);
  const int cell = map_internal::cell_of(key);
  if (block == nullptr || !map_internal::test_bit(block->known, cell)) return std::nullopt;
  return make_node(s, *block, cell, key);
}

void OccupancyMap::for_each_cell(const std::function<void(const Eigen::Vector3i&, float)>& f) const {
  for (const auto& block : storage_->table.blocks) {
    map_internal::for_each_bit(block->known, [&](int cell) {
      f(map_internal::key_of(block->coord, cell), block->log_odds.get(cell));
    });
  }
}

void OccupancyMap::for_each_occupied(const std::function<void(const Eigen::Vector3i&, float)>& f) const {
  for (const auto& block : storage_->table.blocks) {
    map_internal::for_each_bit(block->occupied, [&](int cell) {
      f(map_internal::key_of(block->coord, cell), block->log_odds.get(cell));
    });
  }
}

void OccupancyMap::for_each_occupied_node(const std::function<void(const MapNode&)>& f) const {
  const MapStorage& s = *storage_;
  for (const auto& block : s.table.blocks) {  // block by block: no second lookup per node
    map_internal::for_each_bit(block->occupied, [&](int cell) { f(make_node(s, *block, cell, map_internal::key_of(block->coord, cell))); });
  }
}

namespace {

// The statistics of a cell holding points, in the map frame.
void cell_statistics(const MapStorage& s, const map_internal::Block& block, int cell, const Surface& surface, NodeStatistics& statistics) {
  statistics.key = map_internal::key_of(block.coord, cell);
  statistics.point_count = surface.all.count;
  statistics.mean = (statistics.key.cast<double>().array() + 0.5).matrix() * s.config.resolution + surface.all.mean();
  statistics.covariance = surface.all.covariance();
  statistics.view_sum = surface.view_sum.cast<double>();
}

// Calls f(cell, surface) for every occupied cell of a block that holds points, in cell order. Its
// record is the next of the block's list for each cell with one (no rank count per cell).
template <typename F>
void for_each_occupied_surface_record(const MapStorage& s, const map_internal::Block& block, F&& f) {
  std::size_t slot = 0;
  map_internal::for_each_bit(block.has_surface, [&](int cell) {
    const Surface& surface = s.surfaces[block.surface_ids[slot++]];
    if (map_internal::test_bit(block.occupied, cell) && surface.all.count > 0) f(cell, surface);
  });
}

// Every occupied cell holding points, block by block: its statistics (map frame) and its surface.
template <typename F>
void for_each_statistics(const MapStorage& s, F&& f) {
  NodeStatistics statistics;
  const auto& blocks = s.table.blocks;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    // The next block's records, up to their point reservoir (f may read the plane too), start
    // loading while this one is read, as in append_occupied_statistics below.
    if (b + 1 < blocks.size()) {
      for (const std::uint32_t id : blocks[b + 1]->surface_ids) {
        const auto* record = reinterpret_cast<const char*>(&s.surfaces[id]);
        __builtin_prefetch(record);
        __builtin_prefetch(record + 64);
        __builtin_prefetch(record + 128);
        __builtin_prefetch(record + offsetof(Surface, ring) - 1);
      }
    }
    const map_internal::Block* block = blocks[b];
    for_each_occupied_surface_record(s, *block, [&](int cell, const Surface& surface) {
      cell_statistics(s, *block, cell, surface, statistics);
      f(statistics, surface);
    });
  }
}

}  // namespace

void OccupancyMap::for_each_occupied_statistics(const std::function<void(const NodeStatistics&)>& f) const {
  for_each_statistics(*storage_, [&](const NodeStatistics& statistics, const Surface&) { f(statistics); });
}

namespace {

// A block's cells in Morton order: the cell at each Morton position within the block, and back.
struct BlockMortonTables {
  std::array<std::uint16_t, map_internal::kBlockCells> cell_at{};
  std::array<std::uint16_t, map_internal::kBlockCells> position_of{};
  BlockMortonTables() noexcept {
    for (int cell = 0; cell < map_internal::kBlockCells; ++cell) {
      const auto m = static_cast<std::uint16_t>(common::morton_code(map_internal::key_of(Eigen::Vector3i::Zero(), cell)) & (map_internal::kBlockCells - 1U));
      cell_at[m] = static_cast<std::uint16_t>(cell);
      position_of[static_cast<std::size_t>(cell)] = m;
    }
  }
};

}  // namespace

void OccupancyMap::append_occupied_statistics(std::vector<NodeStatistics>& out) const {
  static const BlockMortonTables tables;
  const MapStorage& s = *storage_;
  out.reserve(out.size() + num_surfaces());
  // 1. The blocks that hold occupied cells, by the Morton code of their coordinates (within 2^20:
  //    inserts stop at 2^19 cells).
  std::vector<std::pair<std::uint64_t, const map_internal::Block*>> blocks;
  for (const auto& block : s.table.blocks) {
    if (map_internal::any_bit(block->occupied)) blocks.emplace_back(common::morton_code(block->coord), block);
  }
  std::sort(blocks.begin(), blocks.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  // 2. Each block's cells in Morton order: block code, then cell code, is the keys' Morton order.
  std::array<const Surface*, map_internal::kBlockCells> surface_at{};
  NodeStatistics statistics;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    // What NodeStatistics reads of the next block's records (count, moments, view sum: their first
    // 92 bytes, at most three cache lines) starts loading while this one is read: the records lie
    // scattered over the pool (allocated in scan order). Written out here: the same prefetches
    // in a helper function measured 2 ms slower on the street's 94k cells.
    if (b + 1 < blocks.size()) {
      for (const std::uint32_t id : blocks[b + 1].second->surface_ids) {
        const auto* record = reinterpret_cast<const char*>(&s.surfaces[id]);
        __builtin_prefetch(record);
        __builtin_prefetch(record + 64);
        __builtin_prefetch(record + offsetof(Surface, view_sum) + sizeof(Surface::view_sum) - 1);
      }
    }
    const map_internal::Block* block = blocks[b].second;
    map_internal::Mask by_position{};
    for_each_occupied_surface_record(s, *block, [&](int cell, const Surface& surface) {
      const std::uint16_t position = tables.position_of[static_cast<std::size_t>(cell)];
      map_internal::set_bit(by_position, position);
      surface_at[position] = &surface;
    });
    map_internal::for_each_bit(by_position, [&](int position) {
      cell_statistics(s, *block, tables.cell_at[static_cast<std::size_t>(position)], *surface_at[static_cast<std::size_t>(position)], statistics);
      out.push_back(statistics);
    });
  }
}

void OccupancyMap::for_each_occupied_surface(
    const std::function<void(const NodeStatistics&, const std::optional<Eigen::Vector3d>&)>& f) const {
  const NormalMode mode = storage_->config.normal_mode;
  for_each_statistics(*storage_, [&](const NodeStatistics& statistics, const Surface& surface) {
    f(statistics, map_internal::node_normal(surface, mode));
  });
}

namespace {

// How far from the map origin float map coordinates keep the cell size: 2^19 cells.
double map_origin_limit(double resolution) { return std::ldexp(resolution, 19); }
// Checked in double, before a float cast could hide it; false for NaN.
bool within_limit(const Eigen::Vector3d& point_map, double limit) { return point_map.cwiseAbs().maxCoeff() < limit; }

}  // namespace

void require_near_map_origin(const Eigen::Vector3d& point_map, double resolution, const std::string& context, const std::string& what) {
  const double limit = map_origin_limit(resolution);
  if (within_limit(point_map, limit)) return;
  throw InvalidArgument(context + ": " + what + " at (" + std::to_string(point_map.x()) + ", " + std::to_string(point_map.y()) + ", " +
                        std::to_string(point_map.z()) + ") m in the map frame is beyond " + std::to_string(limit) +
                        " m (2^19 cells) from the map origin, where float map coordinates lose the cell size; "
                        "give a T_map_cloud that brings the scan near the map origin (e.g. minus its UTM origin)");
}

MapFrameScan to_map_frame(const PointCloud& cloud, const std::vector<std::size_t>& indices, const Eigen::Isometry3d& T_map_cloud,
                          double resolution, const std::string& context) {
  MapFrameScan scan;
  const Eigen::Isometry3d T_map_points = T_map_cloud * Eigen::Translation3d(cloud.origin);
  scan.points.resize(indices.size());
  // The check inline, require_near_map_origin only for its message: a call per point built the
  // message's std::string argument each time (~80 instructions a point).
  const double limit = map_origin_limit(resolution);
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const Eigen::Vector3d p = T_map_points * cloud.points[indices[k]].cast<double>();
    if (!within_limit(p, limit)) require_near_map_origin(p, resolution, context, "a point");
    scan.points[k] = p.cast<float>();
  }
  scan.sensor = T_map_points * cloud.sensor_origin();  // like the points, relative to origin
  require_near_map_origin(scan.sensor, resolution, context, "the sensor");
  return scan;
}

std::vector<Eigen::Vector3i> OccupancyMap::occupied_cells() const {
  std::vector<Eigen::Vector3i> keys;
  keys.reserve(storage_->num_occupied);
  for_each_occupied([&](const Eigen::Vector3i& key, float) { keys.push_back(key); });
  return keys;
}

std::size_t OccupancyMap::num_known_cells() const noexcept { return storage_->num_known; }
std::size_t OccupancyMap::num_occupied_cells() const noexcept { return storage_->num_occupied; }
std::size_t OccupancyMap::num_blocks() const noexcept { return storage_->table.blocks.size(); }
std::size_t OccupancyMap::num_surfaces() const noexcept {
  return storage_->surfaces.live();
}
std::size_t OccupancyMap::num_scans() const noexcept { return storage_->num_scans; }

std::size_t OccupancyMap::surface_bytes() noexcept { return sizeof(Surface); }
std::size_t OccupancyMap::block_bytes() noexcept { return sizeof(Block); }

std::size_t OccupancyMap::memory_usage_bytes() const noexcept {
  const MapStorage& s = *storage_;
  std::size_t bytes = s.table.table_bytes();
  for (const Block* block : s.table.blocks) {
    bytes += block->surface_ids.capacity() * sizeof(std::uint32_t) + block->log_odds.heap_bytes();
  }
  bytes += s.surfaces.bytes();
  return bytes;
}

}  // namespace planemap
