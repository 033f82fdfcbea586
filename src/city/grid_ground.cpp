// Ground of clouds without a sensor geometry (airborne, unorganized, UTM re-centred by the reader):
// square cells, each with a plane fitted to its lowest points, kept when its lowest surface is not
// far above the median of the cells around it (a roof is), else the flat median surface.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "city_detail.hpp"
#include "ground_methods.hpp"

namespace planemap::city_detail {
namespace {

struct Grid {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  int nx = 0, ny = 0;
  double cell = 1.0;
  [[nodiscard]] int index(const Eigen::Vector3f& q) const {
    const int ix = std::clamp(static_cast<int>((q.x() - min.x()) / cell), 0, nx - 1);
    const int iy = std::clamp(static_cast<int>((q.y() - min.y()) / cell), 0, ny - 1);
    return iy * nx + ix;
  }
};

// Mean height of the k lowest values (k clamped to the count).
double lowest_mean(std::vector<float>& z, int k) {
  const auto n = static_cast<std::ptrdiff_t>(std::min<std::size_t>(z.size(), static_cast<std::size_t>(k)));
  std::nth_element(z.begin(), z.begin() + n - 1, z.end());
  double sum = 0.0;
  for (std::ptrdiff_t i = 0; i < n; ++i) sum += z[static_cast<std::size_t>(i)];
  return sum / static_cast<double>(n);
}

}  // namespace

void segment_grid(const std::vector<Eigen::Vector3f>& p, const GroundSegmentationSettings& s, GroundSegmentation& out) {
  // 1. The grid over the finite points (coordinates relative to the cloud origin: float is exact enough).
  Grid g;
  g.cell = s.grid_cell_m;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& q : p) {
    if (!q.allFinite()) continue;
    lo = lo.cwiseMin(q.head<2>().cast<double>());
    hi = hi.cwiseMax(q.head<2>().cast<double>());
  }
  g.min = lo;
  g.nx = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / g.cell + 1e-9)));
  g.ny = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / g.cell + 1e-9)));
  const auto cells = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny);
  std::vector<std::vector<std::uint32_t>> members(cells);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i].allFinite()) members[static_cast<std::size_t>(g.index(p[i]))].push_back(static_cast<std::uint32_t>(i));
  }
  // 2. Per cell: the lowest surface (mean of the seed_count lowest) and a plane fitted to it.
  std::vector<double> lowest(cells, std::numeric_limits<double>::quiet_NaN());
  std::vector<FittedPlane> fits(cells);
  std::vector<float> z;
  for (std::size_t c = 0; c < cells; ++c) {
    if (members[c].empty()) continue;
    z.clear();
    for (const auto i : members[c]) z.push_back(p[i].z());
    lowest[c] = lowest_mean(z, s.seed_count);
    PlaneSums sums;
    for (const auto i : members[c]) if (p[i].z() < lowest[c] + s.seed_margin_m) sums.add(p[i]);
    fits[c] = fit_plane(sums);
  }
  // 3. Check each cell against the median lowest surface of its window; 4. label the band.
  out.cells.resize(cells);
  std::vector<double> window;
  for (int iy = 0; iy < g.ny; ++iy) {
    for (int ix = 0; ix < g.nx; ++ix) {
      const auto c = static_cast<std::size_t>(iy * g.nx + ix);
      GroundCell& cell = out.cells[c];
      cell.r0 = g.min.x() + ix * g.cell;
      cell.r1 = cell.r0 + g.cell;
      cell.a0 = g.min.y() + iy * g.cell;
      cell.a1 = cell.a0 + g.cell;
      cell.num_points = static_cast<std::uint32_t>(members[c].size());
      if (members[c].empty()) continue;
      window.clear();
      for (int dy = -s.grid_window; dy <= s.grid_window; ++dy) {
        for (int dx = -s.grid_window; dx <= s.grid_window; ++dx) {
          const int jx = ix + dx, jy = iy + dy;
          if (jx < 0 || jy < 0 || jx >= g.nx || jy >= g.ny) continue;
          const double v = lowest[static_cast<std::size_t>(jy * g.nx + jx)];
          if (!std::isnan(v)) window.push_back(v);
        }
      }
      std::nth_element(window.begin(), window.begin() + static_cast<std::ptrdiff_t>(window.size() / 2), window.end());
      const double median = window[window.size() / 2];
      const bool keep = fits[c].valid && fits[c].normal.z() >= s.min_normal_z &&
                        lowest[c] <= median + s.grid_step_tolerance_m;
      cell.plane = keep ? GroundPlane{fits[c].normal, fits[c].offset} : GroundPlane{Eigen::Vector3d::UnitZ(), -median};
      cell.fitted = keep;
      for (const auto i : members[c]) {
        const double h = cell.plane.signed_distance(p[i].cast<double>());
        out.is_ground[i] = h < s.grid_ground_above_m && h > -s.ground_below_m ? 1 : 0;
      }
    }
  }
}

}  // namespace planemap::city_detail
