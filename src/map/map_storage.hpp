#pragma once
// State of an OccupancyMap (private to the map layer): blocks, surface records, log-odds constants
// and the scratch buffers of one insert.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "map/block_grid.hpp"
#include "map/surface.hpp"
#include "planemap/occupancy_map.hpp"

namespace planemap {
namespace map_internal {

/// Surface records in chunks of 256 (~74 KiB, below malloc's mmap threshold): indices stay valid,
/// growing never copies records, and freed records are reused. A chunk is allocated uninitialised
/// and each record initialised when it is handed out, while its lines are about to be written
/// anyway (zeroing whole chunks up front was a third of the insertion of a scan's hits).
class SurfacePool {
 public:
  Surface& operator[](std::uint32_t i) noexcept { return *record(i); }
  const Surface& operator[](std::uint32_t i) const noexcept { return *record(i); }

  /// A fresh record: no points, no plane.
  std::uint32_t allocate() {
    std::uint32_t i = 0;
    if (!free_.empty()) {
      i = free_.back();
      free_.pop_back();
    } else {
      if ((size_ & kMask) == 0) chunks_.push_back(std::make_unique_for_overwrite<Storage[]>(kMask + 1));
      i = size_++;
    }
    ::new (static_cast<void*>(record(i))) Surface;  // default-initialised: zero but for the reservoir's slots
    return i;
  }
  void release(std::uint32_t i) { free_.push_back(i); }
  void clear() {
    chunks_.clear();
    free_.clear();
    size_ = 0;
  }
  [[nodiscard]] std::size_t live() const noexcept { return size_ - free_.size(); }
  [[nodiscard]] std::size_t bytes() const noexcept {
    return chunks_.size() * (kMask + 1) * sizeof(Surface) + free_.capacity() * sizeof(std::uint32_t);
  }

 private:
  static_assert(std::is_trivially_destructible_v<Surface>, "records are dropped without destruction");
  struct alignas(Surface) Storage {
    std::byte bytes[sizeof(Surface)];
  };
  [[nodiscard]] Surface* record(std::uint32_t i) const noexcept {
    return std::launder(reinterpret_cast<Surface*>(chunks_[i >> kShift][i & kMask].bytes));
  }
  static constexpr std::uint32_t kShift = 8;
  static constexpr std::uint32_t kMask = (1U << kShift) - 1U;
  std::vector<std::unique_ptr<Storage[]>> chunks_;
  std::vector<std::uint32_t> free_;
  std::uint32_t size_ = 0;
};

struct MapStorage {
  OccupancyMapConfig config;
  double inv_resolution = 50.0;
  // Eq. (1) in log-odds: l(n | z_1:t) = l(n | z_1:t-1) + l(n | z_t), with the prior P(n) = 0.5.
  float l_hit = 0.0F;
  float l_miss = 0.0F;
  float l_near_miss = 0.0F;
  float l_min = 0.0F;
  float l_max = 0.0F;
  float l_threshold = 0.0F;
  SurfaceParams surface_params;
  Rng rng;
  BlockTable table;
  SurfacePool surfaces;
  std::size_t num_known = 0;
  std::size_t num_occupied = 0;
  std::size_t num_scans = 0;
  // scratch of one insert
  std::vector<std::uint32_t> touched;     // blocks holding scan marks
  std::vector<Eigen::Vector3f> points;    // cloud in the map frame
  std::vector<Eigen::Vector3f> ray_ends;  // discretize: one end per distinct end cell
  std::vector<std::uint32_t> scan_surfaces;  // surface records of the cells hit, once each, in scan order
};

}  // namespace map_internal
}  // namespace planemap
