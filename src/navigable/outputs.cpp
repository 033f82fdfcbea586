// What navigable-space extraction hands to others: the 2D traversability grid (ROS map_server),
// the obstacle mesh and the patches as PLY.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <ostream>
#include <sstream>
#include <string>

#include "navigable/navigable_detail.hpp"
#include "planemap/atomic_file.hpp"
#include "planemap/error.hpp"
#include "planemap/palette.hpp"

namespace planemap {
namespace {

template <typename T>
void put(std::ostream& out, T value) {  // little endian: the only byte order planemap builds for
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

}  // namespace

namespace navigable_detail {
namespace {

constexpr double kGroundBlock = 1.0;  // [m] blocks of the fallback ground height

// Ground height where the grid has no navigable surface: the lowest surface in the 1 m block, or in
// the blocks around it, or the lowest of all.
class GroundHeights {
 public:
  GroundHeights(const TraversabilityGrid& grid, const std::vector<float>& height) : grid_(grid) {
    bw_ = std::max(1, static_cast<int>(std::ceil(grid.width * grid.resolution / kGroundBlock)));
    bh_ = std::max(1, static_cast<int>(std::ceil(grid.height * grid.resolution / kGroundBlock)));
    block_.assign(static_cast<std::size_t>(bw_) * static_cast<std::size_t>(bh_), std::numeric_limits<float>::infinity());
    for (int y = 0; y < grid.height; ++y) {
      for (int x = 0; x < grid.width; ++x) {
        const float h = height[static_cast<std::size_t>(y) * static_cast<std::size_t>(grid.width) + static_cast<std::size_t>(x)];
        if (!std::isfinite(h)) continue;
        float& b = block_[block_index(x, y)];
        b = std::min(b, h);
        lowest_ = std::min(lowest_, static_cast<double>(h));
      }
    }
  }
  [[nodiscard]] bool any() const noexcept { return std::isfinite(lowest_); }
  [[nodiscard]] double at(int x, int y) const {
    const int bx = static_cast<int>(x * grid_.resolution / kGroundBlock);
    const int by = static_cast<int>(y * grid_.resolution / kGroundBlock);
    for (int r = 0; r <= 2; ++r) {
      float best = std::numeric_limits<float>::infinity();
      for (int j = std::max(0, by - r); j <= std::min(bh_ - 1, by + r); ++j)
        for (int i = std::max(0, bx - r); i <= std::min(bw_ - 1, bx + r); ++i)
          best = std::min(best, block_[static_cast<std::size_t>(j) * static_cast<std::size_t>(bw_) + static_cast<std::size_t>(i)]);
      if (std::isfinite(best)) return best;
    }
    return lowest_;
  }

 private:
  [[nodiscard]] std::size_t block_index(int x, int y) const {
    const int bx = std::min(bw_ - 1, static_cast<int>(x * grid_.resolution / kGroundBlock));
    const int by = std::min(bh_ - 1, static_cast<int>(y * grid_.resolution / kGroundBlock));
    return static_cast<std::size_t>(by) * static_cast<std::size_t>(bw_) + static_cast<std::size_t>(bx);
  }
  const TraversabilityGrid& grid_;
  int bw_ = 1, bh_ = 1;
  std::vector<float> block_;
  double lowest_ = std::numeric_limits<double>::infinity();
};

}  // namespace

TraversabilityGrid build_grid(const Leaves& leaves, const std::vector<NavigableSpace>& spaces, const std::vector<DropFace>& drops,
                              const NavigableSpaceConfig& config) {
  TraversabilityGrid grid;
  grid.resolution = config.grid_resolution;
  if (leaves.cells.empty()) return grid;
  // 1. Extent: every observed cell's footprint.
  Eigen::Vector2i lo(INT32_MAX, INT32_MAX), hi(INT32_MIN, INT32_MIN);
  for (const Cell& cell : leaves.cells) {
    lo = lo.cwiseMin(cell.key.head<2>());
    hi = hi.cwiseMax(cell.key.head<2>());
  }
  const double r = leaves.resolution;
  grid.origin = lo.cast<double>() * r;
  const double width = std::ceil((hi.x() + 1 - lo.x()) * r / grid.resolution - 1e-9);
  const double height = std::ceil((hi.y() + 1 - lo.y()) * r / grid.resolution - 1e-9);
  if (width * height > 4.0e8) {
    throw InvalidArgument("navigable space: a traversability grid of " + std::to_string(static_cast<long long>(width)) + " x " +
                          std::to_string(static_cast<long long>(height)) + " cells is too large; raise grid_resolution (now " +
                          std::to_string(grid.resolution) + " m)");
  }
  grid.width = static_cast<int>(width);
  grid.height = static_cast<int>(height);
  const std::size_t size = static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(grid.height);
  grid.cells.assign(size, TraversabilityGrid::kUnknown);
  std::vector<float> surface(size, std::numeric_limits<float>::infinity());
  const auto column = [&](double x) { return std::clamp(static_cast<int>(std::floor((x - grid.origin.x()) / grid.resolution)), 0, grid.width - 1); };
  const auto row = [&](double y) { return std::clamp(static_cast<int>(std::floor((y - grid.origin.y()) / grid.resolution)), 0, grid.height - 1); };
  // 2. Free: grid cells whose centre is under a navigable patch, with the surface height there.
  for (const NavigableSpace& space : spaces) {
    for (std::size_t k = 0; k < space.leaves.size(); ++k) {
      const NavigableLeaf& leaf = leaves.leaves[static_cast<std::size_t>(space.leaves[k])];
      const Polygon3d& patch = space.patches[k];
      if (patch.size() != 4) continue;  // all its cells are under obstacles
      const int x0 = column(patch[0].x() + 0.5 * grid.resolution), x1 = column(patch[2].x() - 0.5 * grid.resolution);
      const int y0 = row(patch[0].y() + 0.5 * grid.resolution), y1 = row(patch[2].y() - 0.5 * grid.resolution);
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
          const std::size_t g = static_cast<std::size_t>(y) * static_cast<std::size_t>(grid.width) + static_cast<std::size_t>(x);
          const double cx = grid.origin.x() + (x + 0.5) * grid.resolution, cy = grid.origin.y() + (y + 0.5) * grid.resolution;
          grid.cells[g] = TraversabilityGrid::kFree;
          surface[g] = std::min(surface[g], static_cast<float>(plane_height(leaf.normal, leaf.offset, cx, cy)));
        }
      }
    }
  }
  // 3. Occupied: obstacle cells higher than a step above the ground and below the robot's height
  //    (ceilings and canopies do not block a ground robot). Occupied wins over free.
  const GroundHeights ground(grid, surface);
  double lowest_obstacle = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < leaves.leaves.size(); ++i) {
    if (leaves.leaves[i].cls != LeafClass::kObstacle) continue;
    for (std::uint32_t c = leaves.cell_begin[i]; c < leaves.cell_end[i]; ++c) lowest_obstacle = std::min(lowest_obstacle, leaves.cells[c].mean.z());
  }
  for (std::size_t i = 0; i < leaves.leaves.size(); ++i) {
    if (leaves.leaves[i].cls != LeafClass::kObstacle) continue;
    for (std::uint32_t c = leaves.cell_begin[i]; c < leaves.cell_end[i]; ++c) {
      const Cell& cell = leaves.cells[c];
      const int x = column(cell.mean.x()), y = row(cell.mean.y());
      const std::size_t g = static_cast<std::size_t>(y) * static_cast<std::size_t>(grid.width) + static_cast<std::size_t>(x);
      const double base = std::isfinite(surface[g]) ? surface[g] : (ground.any() ? ground.at(x, y) : lowest_obstacle);
      const double above = cell.mean.z() - base;
      if (above > config.max_step_height && above < config.robot_height) grid.cells[g] = TraversabilityGrid::kOccupied;
    }
  }
  // 4. Occupied: the drops between patches (a ramp's low side, which no obstacle cell marks), in the
  //    cells on either side of their upper edge: the robot may neither climb nor drive off there.
  const double step = 0.5 * grid.resolution;
  for (const DropFace& face : drops) {
    const Eigen::Vector2d from = face[0].head<2>(), along = face[1].head<2>() - from;
    const double length = along.norm();
    if (!(length > 0.0)) continue;
    const Eigen::Vector2d across = 0.25 * grid.resolution * Eigen::Vector2d(-along.y(), along.x()) / length;
    const auto samples = static_cast<int>(std::ceil(length / step));
    for (int k = 0; k <= samples; ++k) {
      const Eigen::Vector2d p = from + along * (static_cast<double>(k) / samples);
      for (const Eigen::Vector2d& q : {Eigen::Vector2d(p + across), Eigen::Vector2d(p - across)}) {
        grid.cells[static_cast<std::size_t>(row(q.y())) * static_cast<std::size_t>(grid.width) + static_cast<std::size_t>(column(q.x()))] =
            TraversabilityGrid::kOccupied;
      }
    }
  }
  return grid;
}

}  // namespace navigable_detail

void write_mesh_ply(const std::filesystem::path& file, const TriangleMesh& mesh) {
  write_file_atomically(file, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\ncomment planemap obstacle mesh (map frame, metres)\n"
        << "element vertex " << mesh.vertices.size() << "\nproperty double x\nproperty double y\nproperty double z\n"
        << "element face " << mesh.triangles.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const Eigen::Vector3d& v : mesh.vertices) {
      put(out, v.x());
      put(out, v.y());
      put(out, v.z());
    }
    for (const auto& t : mesh.triangles) {
      put(out, static_cast<std::uint8_t>(3));
      for (const std::int32_t i : t) put(out, i);
    }
  });
}

void write_patches_ply(const std::filesystem::path& file, const NavigableSpaceResult& result) {
  std::size_t num_patches = 0;
  for (const NavigableSpace& space : result.spaces)
    for (const Polygon3d& patch : space.patches) num_patches += patch.size() == 4 ? 1 : 0;
  write_file_atomically(file, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\ncomment planemap navigable patches (map frame, metres)\n"
        << "element vertex " << 4 * num_patches << "\nproperty double x\nproperty double y\nproperty double z\n"
        << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
        << "element face " << num_patches << "\nproperty list uchar int vertex_indices\nproperty int space_id\nend_header\n";
    for (const NavigableSpace& space : result.spaces) {
      const auto rgb = label_color(space.id);
      for (const Polygon3d& patch : space.patches) {
        if (patch.size() != 4) continue;
        for (const Eigen::Vector3d& v : patch) {
          put(out, v.x());
          put(out, v.y());
          put(out, v.z());
          for (const std::uint8_t channel : rgb) put(out, channel);
        }
      }
    }
    std::int32_t vertex = 0;
    for (const NavigableSpace& space : result.spaces) {
      for (const Polygon3d& patch : space.patches) {
        if (patch.size() != 4) continue;
        put(out, static_cast<std::uint8_t>(4));
        for (int c = 0; c < 4; ++c) put(out, vertex++);
        put(out, space.id);
      }
    }
  });
}

void write_traversability(const std::filesystem::path& pgm_file, const std::filesystem::path& yaml_file, const TraversabilityGrid& grid) {
  if (grid.width <= 0 || grid.height <= 0) throw OutputError("traversability grid is empty (no observed cells); nothing to write to " + pgm_file.string());
  // PGM rows run top (largest y) to bottom, as map_server reads them.
  write_file_atomically(pgm_file, [&](std::ostream& out) {
    out << "P5\n# planemap traversability: 254 free, 0 occupied, 205 unknown\n" << grid.width << ' ' << grid.height << "\n255\n";
    for (int y = grid.height - 1; y >= 0; --y) {
      out.write(reinterpret_cast<const char*>(grid.cells.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(grid.width)), grid.width);
    }
  });
  std::ostringstream yaml;
  yaml.precision(9);
  yaml << "image: " << pgm_file.filename().string() << "\nmode: trinary\nresolution: " << grid.resolution << "\norigin: [" << grid.origin.x()
       << ", " << grid.origin.y() << ", 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  write_text_file_atomically(yaml_file, yaml.str());
}

}  // namespace planemap
