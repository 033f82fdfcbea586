// The points a regularized alpha shape needs (detail::alpha_shape_support): most samples deep inside
// a dense region can be dropped before the Delaunay triangulation without changing the shape at all.
//
// Why it is exact. P: the points; Q: those kept; a: the alpha radius. Cut the plane into square
// cells of side f <= sqrt(2) a / (m + 1). A disk of radius a holds its inscribed square of side
// sqrt(2) a, hence an m x m window of whole cells that contains the cell of its centre. Call an
// m x m window a *gap* when it holds no point of P. Q is built so that
//   (1) every point of P within a of a gap is in Q, and
//   (2) every m x m window that holds no point of Q is a gap.
// A Delaunay face outside the shape has a circumradius > a. For each of its vertices v, the disk of
// radius a inside its circumcircle and touching it at v is empty, so the window around that disk's
// centre is a gap within a of v: by (1) every vertex is in Q, and the face is a face of DT(Q). Back
// the other way: let x in P \ Q lie in the circumdisk of a face of DT(Q) with radius > a. Either the
// disk of radius a around x lies inside the circumdisk, or x lies in the disk of radius a touching
// the circle at its point nearest x. That disk is empty of Q, so its centre's window is a gap by (2),
// within a of x, and x would be in Q by (1): so the circumdisk is empty of P, and the face is a face
// of DT(P). The faces outside the shape are the same (the grid's padding puts gaps all round the
// points, so the convex hulls agree too), and the shape and its boundary edges are the same.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "geometry/alpha_shape.hpp"

namespace planemap::geometry::detail {
namespace {

constexpr int kWindow = 3;  // m: the windows are 3 x 3 cells, f = sqrt(2) a / 4
constexpr std::size_t kMinPoints = 512;  // fewer: the grid costs more than the points it would save
constexpr double kMaxCellsPerPoint = 64.0;

// Counts of flagged cells over any box of a grid, in four reads (a summed-area table).
class BoxCounts {
 public:
  template <class Flag>
  BoxCounts(int nx, int ny, Flag&& flag) : nx_(nx), ny_(ny), sums_(static_cast<std::size_t>(nx + 1) * (ny + 1), 0) {
    for (int y = 0; y < ny; ++y) {
      std::uint32_t row = 0;
      for (int x = 0; x < nx; ++x) {
        row += flag(x, y) ? 1U : 0U;
        at(x + 1, y + 1) = at(x + 1, y) + row;
      }
    }
  }
  /// Flagged cells in [x0, x1] x [y0, y1], clamped to the grid.
  [[nodiscard]] std::uint32_t count(int x0, int y0, int x1, int y1) const {
    x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, nx_ - 1), y1 = std::min(y1, ny_ - 1);
    if (x0 > x1 || y0 > y1) return 0;
    return at(x1 + 1, y1 + 1) - at(x0, y1 + 1) - at(x1 + 1, y0) + at(x0, y0);
  }

 private:
  [[nodiscard]] std::uint32_t& at(int x, int y) { return sums_[static_cast<std::size_t>(y) * (nx_ + 1) + x]; }
  [[nodiscard]] std::uint32_t at(int x, int y) const { return sums_[static_cast<std::size_t>(y) * (nx_ + 1) + x]; }
  int nx_, ny_;
  std::vector<std::uint32_t> sums_;
};

// The points' cells on a grid padded by @p pad cells all round.
struct PointCells {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // the low corner of cell (0, 0)
  double cell = 0.0;
  int nx = 0, ny = 0;
  std::vector<int> x, y;  // per point
  std::vector<char> occupied;  // per cell, row-major, and one byte more
  [[nodiscard]] std::size_t index(int cx, int cy) const { return static_cast<std::size_t>(cy) * nx + cx; }  // row-major
  [[nodiscard]] bool is_occupied(int cx, int cy) const { return occupied[index(cx, cy)] != 0; }
};

// False when the grid would be too large for the points (a few points spread far apart).
bool make_cells(const std::vector<Eigen::Vector2d>& points, double cell, int pad, PointCells& out) {
  Eigen::Vector2d low = points.front(), high = low;
  for (const Eigen::Vector2d& p : points) low = low.cwiseMin(p), high = high.cwiseMax(p);
  const double inverse_cell = 1.0 / cell;  // a multiplication per coordinate instead of a division
  const Eigen::Vector2d extent = (high - low) * inverse_cell;
  const double cells = (extent.x() + 2.0 * pad + 2.0) * (extent.y() + 2.0 * pad + 2.0);
  if (!(cells <= kMaxCellsPerPoint * static_cast<double>(points.size()) && cells < 1.0e8)) return false;
  out.origin = low - Eigen::Vector2d::Constant(pad * cell);
  out.cell = cell;
  out.nx = static_cast<int>(extent.x()) + 2 * pad + 2;
  out.ny = static_cast<int>(extent.y()) + 2 * pad + 2;
  out.x.resize(points.size()), out.y.resize(points.size());
  out.occupied.assign(static_cast<std::size_t>(out.nx) * out.ny + 1, 0);  // a byte past the last cell: cover_windows reads rows by 4 bytes
  for (std::size_t i = 0; i < points.size(); ++i) {
    out.x[i] = static_cast<int>((points[i].x() - low.x()) * inverse_cell) + pad;
    out.y[i] = static_cast<int>((points[i].y() - low.y()) * inverse_cell) + pad;
    out.occupied[out.index(out.x[i], out.y[i])] = 1;
  }
  return true;
}

// (2): the windows in row order, x fastest; each that holds a point of P but none of Q gets one,
// its point nearest the window's far corner (x + m, y + m): of its points, the one in the most
// windows still to come. Each window sees the points given to those before it, and giving a point
// empties no window, so afterwards no window that holds a point of P is empty of Q. Deep inside a
// dense region this keeps about one point per window (3 x 3 cells, 1.06 a wide); the one point
// per 2 x 2 cells this replaced, with every point of a window left empty given back, kept 40 % more
// of the head-LIDAR ground's points (18,913 -> 13,449 of 63,301).
void cover_windows(const std::vector<Eigen::Vector2d>& points, const PointCells& cells, std::vector<char>& kept) {
  static_assert(kWindow == 3, "a window's row is read as one 4-byte word");
  const int nx = cells.nx, ny = cells.ny, last = kWindow - 1;
  const auto cell_index = [&cells](int x, int y) { return cells.index(x, y); };
  std::vector<char> in_q_cell(static_cast<std::size_t>(nx) * ny + 1, 0);  // a byte past the last cell, as occupied
  for (std::size_t i = 0; i < points.size(); ++i)
    if (kept[i]) in_q_cell[cell_index(cells.x[i], cells.y[i])] = 1;
  // Whether a window holds a flagged cell: its three rows' three cells, each row one word.
  const auto window_has = [&](const std::vector<char>& flags, int x, int y) {
    constexpr std::uint32_t kThreeCells = std::endian::native == std::endian::little ? 0x00FFFFFFU : 0xFFFFFF00U;
    std::uint32_t rows = 0;
    for (int v = y; v <= y + last; ++v) {
      std::uint32_t word = 0;
      std::memcpy(&word, flags.data() + cell_index(x, v), sizeof(word));
      rows |= word;
    }
    return (rows & kThreeCells) != 0U;
  };
  // The points by cell (a counting sort).
  std::vector<std::int32_t> first(static_cast<std::size_t>(nx) * ny + 1, 0), by_cell(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) ++first[cell_index(cells.x[i], cells.y[i]) + 1];
  for (std::size_t c = 1; c < first.size(); ++c) first[c] += first[c - 1];
  std::vector<std::int32_t> next(first.begin(), first.end() - 1);
  for (std::size_t i = 0; i < points.size(); ++i) by_cell[static_cast<std::size_t>(next[cell_index(cells.x[i], cells.y[i])]++)] = static_cast<std::int32_t>(i);
  for (int y = 0; y + last < ny; ++y) {
    for (int x = 0; x + last < nx; ++x) {
      if (window_has(in_q_cell, x, y) || !window_has(cells.occupied, x, y)) continue;
      const Eigen::Vector2d corner = cells.origin + Eigen::Vector2d(x + kWindow, y + kWindow) * cells.cell;
      std::int32_t best = -1;
      double best_d2 = 0.0;
      for (int v = y; v <= y + last; ++v) {
        for (int u = x; u <= x + last; ++u) {
          const std::size_t c = cell_index(u, v);
          for (std::int32_t k = first[c]; k < first[c + 1]; ++k) {
            const std::int32_t i = by_cell[static_cast<std::size_t>(k)];
            const double d2 = (points[static_cast<std::size_t>(i)] - corner).squaredNorm();
            if (best < 0 || d2 < best_d2) best = i, best_d2 = d2;
          }
        }
      }
      kept[static_cast<std::size_t>(best)] = 1;
      in_q_cell[cell_index(cells.x[static_cast<std::size_t>(best)], cells.y[static_cast<std::size_t>(best)])] = 1;
    }
  }
}

}  // namespace

std::vector<Eigen::Vector2d> alpha_shape_support(const std::vector<Eigen::Vector2d>& points, double alpha_radius) {
  if (points.size() < kMinPoints || !(alpha_radius > 0.0)) return points;
  // Cells a little under sqrt(2) a / (m + 1), so that rounding never lets a disk miss its window;
  // (1)'s reach of a is at most floor(a / f) + 1 cells between the cells' indices.
  const double cell = std::sqrt(2.0) * alpha_radius / (kWindow + 1) * (1.0 - 1e-6);
  const int reach = static_cast<int>(std::floor(alpha_radius / cell)) + 1;
  PointCells cells;
  if (!make_cells(points, cell, reach + kWindow + 1, cells)) return points;
  const int nx = cells.nx, ny = cells.ny, last = kWindow - 1;
  // The gaps of P, by their lowest cell.
  const BoxCounts in_p(nx, ny, [&](int x, int y) { return cells.is_occupied(x, y); });
  const auto window_empty = [last](const BoxCounts& counts, int x, int y) { return counts.count(x, y, x + last, y + last) == 0; };
  const BoxCounts gaps(nx, ny, [&](int x, int y) { return x + last < nx && y + last < ny && window_empty(in_p, x, y); });
  // (1): every point whose cell is within reach of a gap's cells (a window starting up to
  // reach + m - 1 cells lower, or up to reach cells higher).
  std::vector<char> kept(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const int x = cells.x[i], y = cells.y[i];
    kept[i] = static_cast<char>(gaps.count(x - reach - last, y - reach - last, x + reach, y + reach) > 0);
  }
  cover_windows(points, cells, kept);
  std::vector<Eigen::Vector2d> support;
  support.reserve(points.size() / 2);
  for (std::size_t i = 0; i < points.size(); ++i)
    if (kept[i]) support.push_back(points[i]);
  return support;
}

}  // namespace planemap::geometry::detail
