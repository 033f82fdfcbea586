// Piecewise ground (issue 4): polar cells around the sensor, each with its own plane fitted to its
// lowest points, checked against the inner neighbour's border and grown outward; then a
// vertical-structure test along the rings removes the feet of walls, cars and trunks.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "city_detail.hpp"
#include "ground_methods.hpp"

namespace planemap::city_detail {
namespace {

// Zones of the polar grid: radial edges growing with range, and sectors per zone keeping the arc
// near max(cell_min_arc_m, fraction * range).
struct PolarGrid {
  std::vector<double> edges;          // zone z spans [edges[z], edges[z+1])
  std::vector<int> sectors;           // per zone
  std::vector<int> first_cell;        // per zone: index of its sector 0
  std::vector<std::int16_t> zone_lut; // zone per 0.05 m of range (-1 outside)
  static constexpr double kLutStep = 0.05;
  [[nodiscard]] int zone_of(double r) const {
    const auto k = static_cast<std::size_t>(r / kLutStep);
    if (k >= zone_lut.size()) return -1;
    int z = zone_lut[k];
    if (z < 0) return -1;
    while (z + 1 < static_cast<int>(sectors.size()) && r >= edges[static_cast<std::size_t>(z) + 1]) ++z;
    while (z > 0 && r < edges[static_cast<std::size_t>(z)]) --z;
    return r >= edges.front() && r < edges.back() ? z : -1;
  }
};

PolarGrid make_grid(const GroundSegmentationSettings& s) {
  PolarGrid g;
  g.edges.push_back(s.min_range_m);
  while (g.edges.back() < s.max_range_m) {
    const double r = g.edges.back();
    g.edges.push_back(std::min(s.max_range_m, r + std::max(s.cell_min_length_m, s.cell_length_fraction * r)));
  }
  int cells = 0;
  for (std::size_t z = 0; z + 1 < g.edges.size(); ++z) {
    const double rc = 0.5 * (g.edges[z] + g.edges[z + 1]);
    const double arc = std::max(s.cell_min_arc_m, s.cell_length_fraction * rc);
    g.sectors.push_back(std::clamp(static_cast<int>(std::lround(2.0 * kPi * rc / arc)), s.min_sectors, s.max_sectors));
    g.first_cell.push_back(cells);
    cells += g.sectors.back();
  }
  g.zone_lut.assign(static_cast<std::size_t>(s.max_range_m / PolarGrid::kLutStep) + 2, -1);
  for (std::size_t k = 0; k < g.zone_lut.size(); ++k) {
    const double r = static_cast<double>(k) * PolarGrid::kLutStep;
    const auto it = std::upper_bound(g.edges.begin(), g.edges.end(), r);
    const auto z = static_cast<long>(it - g.edges.begin()) - 1;
    g.zone_lut[k] = static_cast<std::int16_t>(std::clamp<long>(z, 0, static_cast<long>(g.sectors.size()) - 1));
  }
  return g;
}

// Cell of every finite point within range (-1 otherwise), and its azimuth in [0, 2 pi).
void assign_cells(const std::vector<Eigen::Vector3f>& p, const PolarGrid& g, std::vector<int>& cell,
                  std::vector<float>& azimuth) {
  cell.assign(p.size(), -1);
  azimuth.assign(p.size(), 0.0F);
  const auto two_pi = static_cast<float>(2.0 * kPi);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p[i].allFinite()) continue;
    float a = fast_atan2(p[i].y(), p[i].x());
    if (a < 0.0F) a += two_pi;
    azimuth[i] = a;
    const double x = p[i].x(), y = p[i].y();  // in double: no overflow, and cheaper than hypotf
    const int z = g.zone_of(std::sqrt(x * x + y * y));
    if (z < 0) continue;
    const int sectors = g.sectors[static_cast<std::size_t>(z)];
    const int sector = std::min(static_cast<int>(a * static_cast<float>(sectors) / two_pi), sectors - 1);
    cell[i] = g.first_cell[static_cast<std::size_t>(z)] + sector;
  }
}

// Counting sort of the points by cell: members of cell c are order[start[c] .. start[c+1]).
void bucket(const std::vector<int>& cell, int num_cells, std::vector<std::uint32_t>& start,
            std::vector<std::uint32_t>& order) {
  start.assign(static_cast<std::size_t>(num_cells) + 1, 0);
  for (const int c : cell) if (c >= 0) ++start[static_cast<std::size_t>(c) + 1];
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  order.resize(start.back());
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < cell.size(); ++i) {
    if (cell[i] >= 0) order[fill[static_cast<std::size_t>(cell[i])]++] = static_cast<std::uint32_t>(i);
  }
}

// One cell's plane from its lowest points: the mean height of the seed_count lowest points plus
// seed_margin selects the seeds; then fit_iterations least-squares refits on the inliers.
FittedPlane fit_cell(const std::vector<Eigen::Vector3f>& p, const std::uint32_t* members, std::size_t n,
                     const GroundSegmentationSettings& s, std::vector<float>& scratch) {
  FittedPlane plane;
  if (n < static_cast<std::size_t>(std::max(s.seed_count, 3))) return plane;
  scratch.resize(n);
  for (std::size_t k = 0; k < n; ++k) scratch[k] = p[members[k]].z();
  const auto lowest = static_cast<std::ptrdiff_t>(s.seed_count);
  std::nth_element(scratch.begin(), scratch.begin() + lowest - 1, scratch.end());
  double lpr = 0.0;  // the lowest points' representative height
  for (std::ptrdiff_t k = 0; k < lowest; ++k) lpr += scratch[static_cast<std::size_t>(k)];
  lpr /= static_cast<double>(lowest);
  PlaneSums sums;
  for (std::size_t k = 0; k < n; ++k) if (p[members[k]].z() < lpr + s.seed_margin_m) sums.add(p[members[k]]);
  plane = fit_plane(sums);
  PlaneSums previous = sums;
  for (int it = 0; it < s.fit_iterations && plane.valid; ++it) {
    PlaneSums inliers;
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3f& q = p[members[k]];
      if (std::fabs(plane.normal.dot(q.cast<double>()) + plane.offset) < s.fit_inlier_m) inliers.add(q);
    }
    if (inliers.count < 3) break;
    // The same inliers (same sums, bit for bit) give the same plane: converged.
    if (inliers.count == previous.count && inliers.sum == previous.sum && inliers.outer == previous.outer) break;
    plane = fit_plane(inliers);
    previous = inliers;
  }
  return plane;
}

// Height of a plane at (x, y).
double plane_z(const GroundPlane& g, double x, double y) {
  return -(g.normal.x() * x + g.normal.y() * y + g.offset) / g.normal.z();
}

}  // namespace

namespace {

// Grows the cell planes zone by zone outward. A cell's reference is the flat plane at the height of
// its inner neighbour's plane on their common border (the sensor height for the first zone); its
// own fit is kept when upright enough and when its inliers' centroid lies within step_tolerance +
// step_slope * (distance from that border) of the reference height, else the cell inherits the
// reference. Flat inheritance keeps a tilted plane (a bush, a ramp) from being extrapolated across
// empty cells into the next wall.
void grow_planes(const std::vector<Eigen::Vector3f>& p, const PolarGrid& g, const std::vector<std::uint32_t>& start,
                 const std::vector<std::uint32_t>& order, const GroundSegmentationSettings& s,
                 std::vector<GroundCell>& cells) {
  std::vector<float> scratch;
  cells.assign(start.size() - 1, GroundCell{});
  for (std::size_t z = 0; z + 1 < g.edges.size(); ++z) {
    const int sectors = g.sectors[z];
    for (int sector = 0; sector < sectors; ++sector) {
      GroundCell& c = cells[static_cast<std::size_t>(g.first_cell[z] + sector)];
      c.r0 = g.edges[z];
      c.r1 = g.edges[z + 1];
      c.a0 = 2.0 * kPi * sector / sectors;
      c.a1 = 2.0 * kPi * (sector + 1) / sectors;
      const double mid = 0.5 * (c.a0 + c.a1);
      double reference_z = -s.sensor_height_m;
      if (z > 0) {
        const int inner_sectors = g.sectors[z - 1];
        const int inner = std::min(static_cast<int>(mid * inner_sectors / (2.0 * kPi)), inner_sectors - 1);
        const GroundCell& in = cells[static_cast<std::size_t>(g.first_cell[z - 1] + inner)];
        reference_z = plane_z(in.plane, c.r0 * std::cos(mid), c.r0 * std::sin(mid));
      }
      c.plane = GroundPlane{Eigen::Vector3d::UnitZ(), -reference_z};
      const std::size_t id = static_cast<std::size_t>(g.first_cell[z] + sector);
      c.num_points = start[id + 1] - start[id];
      const FittedPlane f = fit_cell(p, order.data() + start[id], c.num_points, s, scratch);
      if (!f.valid || f.normal.z() < s.min_normal_z) continue;
      const double from_border = std::max(0.0, std::hypot(f.centroid.x(), f.centroid.y()) - c.r0);
      if (std::fabs(f.centroid.z() - reference_z) > s.step_tolerance_m + s.step_slope * from_border) continue;
      c.plane = GroundPlane{f.normal, f.offset};
      c.fitted = true;
    }
  }
}

// Height of every point above its cell's plane (+inf outside the grid); ground within the band.
void label_band(const std::vector<Eigen::Vector3f>& p, const std::vector<int>& cell, const std::vector<GroundCell>& cells,
                const GroundSegmentationSettings& s, std::vector<float>& height, std::vector<std::uint8_t>& is_ground) {
  height.assign(p.size(), std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (cell[i] < 0) continue;
    const GroundPlane& g = cells[static_cast<std::size_t>(cell[i])].plane;
    const double h = g.signed_distance(p[i].cast<double>());
    height[i] = static_cast<float>(h);
    is_ground[i] = h < s.ground_above_m && h > -s.ground_below_m ? 1 : 0;
  }
}

// Vertical-structure test on the range image (rows = rings, columns = azimuth): from a ground
// candidate, climb to the next ring up in the same column (or a neighbouring one) while each step
// stays within vertical_max_step_m horizontally; reaching a point higher than
// vertical_min_height_m above the ground means the candidate is the foot of an object.
void remove_object_feet(const std::vector<Eigen::Vector3f>& p, const std::vector<std::uint16_t>& ring, int num_rings,
                        bool rings_top_down, const std::vector<float>& azimuth, const std::vector<float>& height,
                        const GroundSegmentationSettings& s, std::vector<std::uint8_t>& is_ground) {
  const int W = s.azimuth_columns;
  const auto col_scale = static_cast<float>(W / (2.0 * kPi));
  std::vector<std::int32_t> image(static_cast<std::size_t>(num_rings) * static_cast<std::size_t>(W), -1);
  std::vector<std::int32_t> column(p.size(), -1);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (ring[i] >= num_rings || !p[i].allFinite()) continue;
    column[i] = std::min(static_cast<int>(azimuth[i] * col_scale), W - 1);
    image[static_cast<std::size_t>(ring[i]) * static_cast<std::size_t>(W) + static_cast<std::size_t>(column[i])] =
        static_cast<std::int32_t>(i);
  }
  const int up = rings_top_down ? -1 : 1;
  const auto max_step2 = static_cast<float>(s.vertical_max_step_m * s.vertical_max_step_m);
  const auto lookup = [&](int r, int c) {
    const std::size_t row = static_cast<std::size_t>(r) * static_cast<std::size_t>(W);
    for (const int dc : {0, 1, -1}) {
      const std::int32_t j = image[row + static_cast<std::size_t>((c + dc + W) % W)];
      if (j >= 0) return j;
    }
    return std::int32_t{-1};
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (is_ground[i] == 0U || column[i] < 0) continue;
    std::size_t cur = i;
    int r = ring[i];
    for (int step = 0; step < s.vertical_max_rings; ++step) {
      r += up;
      if (r < 0 || r >= num_rings) break;
      const std::int32_t j = lookup(r, column[i]);
      if (j < 0 || (p[static_cast<std::size_t>(j)].head<2>() - p[cur].head<2>()).squaredNorm() > max_step2) break;
      if (height[static_cast<std::size_t>(j)] > s.vertical_min_height_m) {
        is_ground[i] = 0;
        break;
      }
      cur = static_cast<std::size_t>(j);
    }
  }
}

}  // namespace

void segment_piecewise(const std::vector<Eigen::Vector3f>& p, const std::vector<std::uint16_t>& ring, int num_rings,
                       bool rings_top_down, const GroundSegmentationSettings& s, GroundSegmentation& out) {
  // 1. Polar grid and the cell of every point.
  const PolarGrid g = make_grid(s);
  std::vector<int> cell;
  std::vector<float> azimuth;
  assign_cells(p, g, cell, azimuth);
  std::vector<std::uint32_t> start, order;
  bucket(cell, g.first_cell.back() + g.sectors.back(), start, order);
  // 2. Cell planes grown outward, 3. the height band, 4. the vertical test.
  grow_planes(p, g, start, order, s, out.cells);
  std::vector<float> height;
  label_band(p, cell, out.cells, s, height, out.is_ground);
  if (s.vertical_check && !ring.empty()) remove_object_feet(p, ring, num_rings, rings_top_down, azimuth, height, s, out.is_ground);
}

}  // namespace planemap::city_detail
