// Algorithm 1 (NSD) of the navigable-space paper: planar leaves whose cut polygons meet on their
// shared boundary merge into navigable spaces; sparse leaves take the plane of a navigable
// neighbour they fit; spaces too small for the robot are obstacle tops.

#include <algorithm>
#include <cmath>
#include <deque>
#include <numeric>
#include <span>
#include <unordered_map>

#include "navigable/navigable_detail.hpp"

namespace planemap {

// The shared boundary of two touching closed cubes is a box (face, edge or corner); sampled at the
// corners and the centre of its x-y footprint, both planes must reach it (within the face
// tolerance, in height) and meet there within the step height.
bool leaves_connect(const Eigen::Vector3d& lo_a, double edge_a, const Eigen::Vector3d& normal_a, double offset_a,
                    const Eigen::Vector3d& lo_b, double edge_b, const Eigen::Vector3d& normal_b, double offset_b,
                    const NavigableSpaceConfig& config) {
  const Eigen::Vector3d lo = lo_a.cwiseMax(lo_b);
  const Eigen::Vector3d hi = (lo_a.array() + edge_a).matrix().cwiseMin((lo_b.array() + edge_b).matrix());
  const double slack = 1e-9 * std::max(edge_a, edge_b);
  if ((lo.array() > hi.array() + slack).any()) return false;  // not touching
  if (normal_a.z() <= 0.0 || normal_b.z() <= 0.0) return false;  // not height fields
  const double z_min = lo.z() - config.face_tolerance;
  const double z_max = hi.z() + config.face_tolerance;
  const std::array<Eigen::Vector2d, 5> samples{Eigen::Vector2d(lo.x(), lo.y()), Eigen::Vector2d(hi.x(), lo.y()),
                                               Eigen::Vector2d(lo.x(), hi.y()), Eigen::Vector2d(hi.x(), hi.y()),
                                               Eigen::Vector2d(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()))};
  for (const Eigen::Vector2d& p : samples) {
    const double za = navigable_detail::plane_height(normal_a, offset_a, p.x(), p.y());
    const double zb = navigable_detail::plane_height(normal_b, offset_b, p.x(), p.y());
    if (za < z_min || za > z_max || zb < z_min || zb > z_max) continue;
    if (std::abs(za - zb) <= config.max_step_height) return true;
  }
  return false;
}

namespace navigable_detail {
namespace {

struct DisjointSets {
  std::vector<std::int32_t> parent;
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::int32_t find(std::int32_t i) {
    while (parent[static_cast<std::size_t>(i)] != i) {
      parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
      i = parent[static_cast<std::size_t>(i)];
    }
    return i;
  }
  void unite(std::int32_t a, std::int32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
};

// The leaves touching each leaf, as one list per leaf (CSR: a leaf's list is
// list[begin[i]..begin[i+1]]).
struct Adjacency {
  std::vector<std::uint32_t> begin;
  std::vector<std::int32_t> list;
  [[nodiscard]] std::span<const std::int32_t> of(std::size_t i) const { return {list.data() + begin[i], list.data() + begin[i + 1]}; }
};

// The touching pairs among the leaves in @p wanted, once per side: each pair is found from its
// smaller leaf (or both, if equal). Each leaf's list holds its pairs in the order they are found.
Adjacency adjacency(const Leaves& leaves, const LeafIndex& index, const std::vector<char>& wanted) {
  std::vector<std::pair<std::int32_t, std::int32_t>> pairs;  // (leaf, touching leaf), once each
  std::vector<std::int32_t> touching;
  for (std::size_t i = 0; i < leaves.leaves.size(); ++i) {
    if (!wanted[i]) continue;
    index.touching(leaves, static_cast<std::int32_t>(i), touching);
    for (const std::int32_t j : touching) {
      if (!wanted[static_cast<std::size_t>(j)]) continue;
      const bool same_level = leaves.leaves[static_cast<std::size_t>(j)].level == leaves.leaves[i].level;
      if (same_level && j < static_cast<std::int32_t>(i)) continue;  // found from j's side already
      pairs.emplace_back(static_cast<std::int32_t>(i), j);
    }
  }
  Adjacency out;
  std::vector<std::uint32_t> next;
  mirrored_lists(leaves.leaves.size(), pairs, out.begin, out.list, next);
  return out;
}

bool connect(const Leaves& leaves, std::int32_t a, std::int32_t b, const NavigableSpaceConfig& config) {
  const NavigableLeaf& la = leaves.leaves[static_cast<std::size_t>(a)];
  const NavigableLeaf& lb = leaves.leaves[static_cast<std::size_t>(b)];
  return leaves_connect(leaves.lower_corner(la), leaves.edge(la.level), la.normal, la.offset, leaves.lower_corner(lb),
                        leaves.edge(lb.level), lb.normal, lb.offset, config);
}

// A sparse leaf fits a navigable neighbour's plane when its points' RMS distance to the plane is
// within the face tolerance and the plane passes through its cube there.
bool fits_plane(const Leaves& leaves, std::int32_t sparse, const Eigen::Vector3d& normal, double offset, const NavigableSpaceConfig& config) {
  const NavigableLeaf& leaf = leaves.leaves[static_cast<std::size_t>(sparse)];
  const double along = normal.dot(leaf.mean) - offset;
  const double mse = normal.dot(leaves.covariance[static_cast<std::size_t>(sparse)] * normal) + along * along;
  if (mse > config.face_tolerance * config.face_tolerance) return false;
  const double z = plane_height(normal, offset, leaf.mean.x(), leaf.mean.y());
  const double z0 = leaves.lower_corner(leaf).z();
  return z >= z0 - config.face_tolerance && z <= z0 + leaves.edge(leaf.level) + config.face_tolerance;
}

// Lowest navigable surface per 1 m column block: the ground a sparse leaf stands on.
class GroundBlocks {
 public:
  void add(const Eigen::Vector3d& p) {
    auto [it, inserted] = lowest_.try_emplace(block(p.x(), p.y()), p.z());
    if (!inserted) it->second = std::min(it->second, p.z());
    any_ = true;
  }
  // The ground under (x, y): its block's, else the lowest in the blocks around (up to 3 m); NaN if none.
  [[nodiscard]] double at(double x, double y) const {
    const std::int64_t bx = static_cast<std::int64_t>(std::floor(x)), by = static_cast<std::int64_t>(std::floor(y));
    for (std::int64_t r = 0; r <= 3 && any_; ++r) {
      double best = INFINITY;
      for (std::int64_t dy = -r; dy <= r; ++dy)
        for (std::int64_t dx = -r; dx <= r; ++dx)
          if (const auto it = lowest_.find(pack(bx + dx, by + dy)); it != lowest_.end()) best = std::min(best, it->second);
      if (std::isfinite(best)) return best;
    }
    return NAN;
  }

 private:
  static std::uint64_t pack(std::int64_t x, std::int64_t y) { return (static_cast<std::uint64_t>(x + (1LL << 31)) << 32) | static_cast<std::uint64_t>(y + (1LL << 31)); }
  static std::uint64_t block(double x, double y) { return pack(static_cast<std::int64_t>(std::floor(x)), static_cast<std::int64_t>(std::floor(y))); }
  std::unordered_map<std::uint64_t, double> lowest_;
  bool any_ = false;
};

// A sparse leaf is an obstacle when its points reach up (a pole's scan line: its cells' means
// spread, or +-2 sigma of one cell) or stand above the ground around it (a facade's scan line).
bool sparse_obstacle(const Leaves& leaves, std::size_t i, const GroundBlocks& ground, double height) {
  double lowest = INFINITY, highest = -INFINITY;
  for (std::uint32_t c = leaves.cell_begin[i]; c < leaves.cell_end[i]; ++c) {
    lowest = std::min(lowest, leaves.cells[c].mean.z());
    highest = std::max(highest, leaves.cells[c].mean.z());
  }
  if (std::max(highest - lowest, 4.0 * std::sqrt(std::max(leaves.covariance[i](2, 2), 0.0))) >= height) return true;
  const Eigen::Vector3d& mean = leaves.leaves[i].mean;
  const double below = ground.at(mean.x(), mean.y());
  return std::isfinite(below) && lowest - below >= height;
}

double patch_area(const Polygon3d& patch, const Eigen::Vector3d& normal) {
  if (patch.size() < 4) return 0.0;
  return (patch[1].x() - patch[0].x()) * (patch[2].y() - patch[1].y()) / normal.z();
}

}  // namespace

void ObstacleColumns::add(const Cell& cell) {
  auto [extent, inserted] = extent_.try_emplace(pack_key(Eigen::Vector3i(cell.key.x(), cell.key.y(), 0)), {cell.mean.z(), cell.mean.z()});
  if (!inserted) {
    extent->first = std::min(extent->first, cell.mean.z());
    extent->second = std::max(extent->second, cell.mean.z());
  }
}

bool ObstacleColumns::blocks(const Eigen::Vector2i& column, double z, double max_step, double robot_height) const {
  const std::pair<double, double>* extent = extent_.find(pack_key(Eigen::Vector3i(column.x(), column.y(), 0)));
  if (extent == nullptr) return false;
  return extent->second - z > max_step && extent->first - z < robot_height;
}

Polygon3d leaf_patch(const Leaves& leaves, std::int32_t index, const ObstacleColumns& obstacles, double max_step, double robot_height) {
  const auto i = static_cast<std::size_t>(index);
  const NavigableLeaf& leaf = leaves.leaves[i];
  // The square is cut to the footprint of the leaf's cells, less the cells under an obstacle (a
  // wall's foot: range noise carries floor points a cell into it).
  const double r = leaves.resolution;
  Eigen::Vector2i lo(INT32_MAX, INT32_MAX), hi(INT32_MIN, INT32_MIN);
  for (std::uint32_t c = leaves.cell_begin[i]; c < leaves.cell_end[i]; ++c) {
    const Cell& cell = leaves.cells[c];
    if (obstacles.blocks(cell.key.head<2>(), cell.mean.z(), max_step, robot_height)) continue;
    lo = lo.cwiseMin(cell.key.head<2>());
    hi = hi.cwiseMax(cell.key.head<2>());
  }
  if (lo.x() > hi.x()) return {};
  const Eigen::Vector3d corner = leaves.lower_corner(leaf);
  const double e = leaves.edge(leaf.level);
  const double x0 = std::max(corner.x(), lo.x() * r), x1 = std::min(corner.x() + e, (hi.x() + 1) * r);
  const double y0 = std::max(corner.y(), lo.y() * r), y1 = std::min(corner.y() + e, (hi.y() + 1) * r);
  Polygon3d patch;
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y0), Eigen::Vector2d(x1, y1), Eigen::Vector2d(x0, y1)}) {
    patch.emplace_back(p.x(), p.y(), plane_height(leaf.normal, leaf.offset, p.x(), p.y()));
  }
  return patch;
}

namespace {

// The state of one merge: which leaves are navigable so far, their unions and their neighbours.
struct Merge {
  Leaves& leaves;
  const NavigableSpaceConfig& config;
  DisjointSets sets;
  std::vector<char> navigable;
  LeafIndex index;
  Adjacency adjacent;

  Merge(Leaves& l, const NavigableSpaceConfig& c) : leaves(l), config(c), sets(l.leaves.size()), navigable(l.leaves.size(), 0), index(l) {
    const auto& all = leaves.leaves;
    std::vector<char> candidate(all.size(), 0);
    for (std::size_t i = 0; i < all.size(); ++i) {
      navigable[i] = static_cast<char>(all[i].planar && all[i].cls != LeafClass::kObstacle);
      candidate[i] = static_cast<char>(navigable[i] || all[i].sparse);
    }
    // Only navigable and sparse leaves merge or adopt: obstacles need no neighbours.
    adjacent = adjacency(leaves, index, candidate);
  }

  [[nodiscard]] std::int32_t root(std::size_t i) { return sets.find(static_cast<std::int32_t>(i)); }
};

// Algorithm 1: touching planar leaves whose cut polygons meet are one space.
void unite_planar_leaves(Merge& m) {
  for (std::size_t i = 0; i < m.leaves.leaves.size(); ++i) {
    if (!m.navigable[i]) continue;
    for (const std::int32_t j : m.adjacent.of(i)) {
      if (j > static_cast<std::int32_t>(i) && m.navigable[static_cast<std::size_t>(j)] && connect(m.leaves, static_cast<std::int32_t>(i), j, m.config)) {
        m.sets.unite(static_cast<std::int32_t>(i), j);
      }
    }
  }
}

// Sparse leaves (one scan line, a few points) continue the plane of a navigable neighbour they fit,
// breadth first, so far scan lines on a road extend its space.
void adopt_sparse_leaves(Merge& m) {
  auto& all = m.leaves.leaves;
  std::deque<std::int32_t> queue;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (m.navigable[i]) queue.push_back(static_cast<std::int32_t>(i));
  while (!queue.empty()) {
    const std::int32_t a = queue.front();
    queue.pop_front();
    const NavigableLeaf& from = all[static_cast<std::size_t>(a)];
    for (const std::int32_t s : m.adjacent.of(static_cast<std::size_t>(a))) {
      NavigableLeaf& leaf = all[static_cast<std::size_t>(s)];
      if (!leaf.sparse || m.navigable[static_cast<std::size_t>(s)] || !fits_plane(m.leaves, s, from.normal, from.offset, m.config)) continue;
      leaf.normal = from.normal;
      leaf.offset = from.offset;
      m.navigable[static_cast<std::size_t>(s)] = 1;
      m.sets.unite(a, s);
      queue.push_back(s);
    }
  }
}

// The components as spaces, by decreasing patch area; those smaller than the robot needs are left
// out (obstacle tops). Per leaf: its patch; per root: its space, or -1.
std::vector<NavigableSpace> form_spaces(Merge& m, std::vector<Polygon3d>& patches, std::vector<std::int32_t>& space_of_root) {
  const auto& all = m.leaves.leaves;
  const std::size_t n = all.size();
  ObstacleColumns obstacles;
  for (std::size_t i = 0; i < n; ++i) {
    if (m.navigable[i] || all[i].sparse) continue;
    for (std::uint32_t c = m.leaves.cell_begin[i]; c < m.leaves.cell_end[i]; ++c) obstacles.add(m.leaves.cells[c]);
  }
  std::vector<double> area(n, 0.0);
  patches.assign(n, {});
  for (std::size_t i = 0; i < n; ++i) {
    if (!m.navigable[i]) continue;
    patches[i] = leaf_patch(m.leaves, static_cast<std::int32_t>(i), obstacles, m.config.max_step_height, m.config.robot_height);
    area[static_cast<std::size_t>(m.root(i))] += patch_area(patches[i], all[i].normal);
  }
  std::vector<std::int32_t> roots;
  for (std::size_t i = 0; i < n; ++i)
    if (m.navigable[i] && m.root(i) == static_cast<std::int32_t>(i) && area[i] >= m.config.min_space_area) roots.push_back(static_cast<std::int32_t>(i));
  std::stable_sort(roots.begin(), roots.end(), [&](std::int32_t a, std::int32_t b) { return area[static_cast<std::size_t>(a)] > area[static_cast<std::size_t>(b)]; });
  space_of_root.assign(n, -1);
  std::vector<NavigableSpace> spaces(roots.size());
  for (std::size_t k = 0; k < roots.size(); ++k) {
    space_of_root[static_cast<std::size_t>(roots[k])] = static_cast<std::int32_t>(k);
    spaces[k].id = static_cast<std::int32_t>(k);
    spaces[k].patch_area = area[static_cast<std::size_t>(roots[k])];
  }
  return spaces;
}

// Final classes: space leaves are navigable (with their patches); planar leaves of small spaces are
// obstacles; sparse leaves left over are obstacles when they reach up (a pole's scan line), touch
// a non-sparse obstacle leaf (the foot of a kerb or a wall, below the height test) or a sparse one
// that reaches up (a car's lowest scan line), or hold part of a surface that rises by more than a
// step within one x-y column (the scan lines on a kerb's face, each a sparse leaf), else unknown.
void classify_leaves(Merge& m, std::vector<Polygon3d>& patches, const std::vector<std::int32_t>& space_of_root, std::vector<NavigableSpace>& spaces) {
  auto& all = m.leaves.leaves;
  const auto in_space = [&](std::size_t k) { return m.navigable[k] && space_of_root[static_cast<std::size_t>(m.root(k))] >= 0; };
  GroundBlocks ground;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (in_space(i)) ground.add(all[i].mean);
  // Whether one of the leaves that touch it is an obstacle (not sparse, in no space).
  const auto touches_obstacle = [&](const std::vector<std::int32_t>& touching) {
    return std::any_of(touching.begin(), touching.end(), [&](std::int32_t j) {
      const auto k = static_cast<std::size_t>(j);
      return !all[k].sparse && !in_space(k);
    });
  };
  // Whether the surface rises by more than a step within one x-y column of the leaf's cells, among
  // its cells and those of the leaves that touch it: a scan line on a kerb's face above the
  // road's, or stacked on the next one.
  const auto column_rises = [&](std::size_t i, const std::vector<std::int32_t>& touching) {
    const auto column = [&](std::uint32_t c) { return m.leaves.cells[c].key.head<2>(); };
    double lowest = INFINITY, highest = -INFINITY;
    const auto take = [&](std::size_t k) {
      for (std::uint32_t c = m.leaves.cell_begin[k]; c < m.leaves.cell_end[k]; ++c) {
        bool shared = k == i;
        for (std::uint32_t own = m.leaves.cell_begin[i]; own < m.leaves.cell_end[i] && !shared; ++own) shared = column(own) == column(c);
        if (!shared) continue;
        lowest = std::min(lowest, m.leaves.cells[c].mean.z());
        highest = std::max(highest, m.leaves.cells[c].mean.z());
      }
    };
    take(i);
    for (const std::int32_t j : touching) take(static_cast<std::size_t>(j));
    return highest - lowest >= m.config.max_step_height;
  };
  // The sparse leaves that reach up or stand above the ground: obstacles, and what a low sparse
  // leaf touching one belongs to (a car's lowest scan line beside the lines on its side).
  std::vector<char> tall(all.size(), 0);
  for (std::size_t i = 0; i < all.size(); ++i)
    if (all[i].sparse && !in_space(i)) tall[i] = sparse_obstacle(m.leaves, i, ground, m.config.sparse_obstacle_height) ? 1 : 0;
  std::vector<std::int32_t> touching;
  for (std::size_t i = 0; i < all.size(); ++i) {
    NavigableLeaf& leaf = all[i];
    const std::int32_t space = m.navigable[i] ? space_of_root[static_cast<std::size_t>(m.root(i))] : -1;
    if (space >= 0) {
      leaf.cls = LeafClass::kNavigable;
      leaf.space = space;
      spaces[static_cast<std::size_t>(space)].leaves.push_back(static_cast<std::int32_t>(i));
      spaces[static_cast<std::size_t>(space)].patches.push_back(std::move(patches[i]));
    } else if (leaf.sparse) {
      bool obstacle = tall[i] != 0;
      if (!obstacle) {
        m.index.touching(m.leaves, static_cast<std::int32_t>(i), touching);
        obstacle = touches_obstacle(touching) || column_rises(i, touching) ||
                   std::any_of(touching.begin(), touching.end(), [&](std::int32_t j) { return tall[static_cast<std::size_t>(j)] != 0; });
      }
      leaf.cls = obstacle ? LeafClass::kObstacle : LeafClass::kUnknown;
    } else {
      leaf.cls = LeafClass::kObstacle;
    }
  }
}

// Whether leaf i has a cell within two cells of the segment p-q, which runs along a boundary
// between map cells (a sparse leaf's cells lie a cell or two apart).
bool has_cell_beside(const Leaves& leaves, std::size_t i, const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
  constexpr int kSlack = 2;
  const double r = leaves.resolution;
  const int axis = std::abs(p.x() - q.x()) < std::abs(p.y() - q.y()) ? 0 : 1;  // the line is x = const (0) or y = const (1)
  const int along = 1 - axis;
  const auto line = static_cast<int>(std::lround(p[axis] / r));
  const auto lo = static_cast<int>(std::floor(std::min(p[along], q[along]) / r + 1e-9));
  const auto hi = static_cast<int>(std::ceil(std::max(p[along], q[along]) / r - 1e-9));
  for (std::uint32_t c = leaves.cell_begin[i]; c < leaves.cell_end[i]; ++c) {
    const Eigen::Vector3i& key = leaves.cells[c].key;
    if (key[axis] >= line - kSlack && key[axis] < line + kSlack && key[along] >= lo - kSlack && key[along] < hi + kSlack) return true;
  }
  return false;
}

// The drops between the patches of touching navigable leaves, each pair once, where both leaves
// have cells along the drop (a patch is the bounding box of its leaf's cells, which may reach past
// them: under a ramp, for a floor leaf with a few cells at the ramp's foot).
void find_drops(const Merge& m, MergeResult& out) {
  const auto& all = m.leaves.leaves;
  std::vector<const Polygon3d*> patch_of(all.size(), nullptr);
  for (const NavigableSpace& space : out.spaces)
    for (std::size_t k = 0; k < space.leaves.size(); ++k)
      if (space.patches[k].size() == 4) patch_of[static_cast<std::size_t>(space.leaves[k])] = &space.patches[k];
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (patch_of[i] == nullptr) continue;
    for (const std::int32_t j : m.adjacent.of(i)) {
      const auto k = static_cast<std::size_t>(j);
      if (k <= i || patch_of[k] == nullptr) continue;
      const std::size_t first = out.drops.size();
      add_drop_faces(*patch_of[i], all[i].normal, all[i].offset, *patch_of[k], all[k].normal, all[k].offset, m.config.max_step_height, out.drops);
      const auto observed = [&](const DropFace& face) {
        return has_cell_beside(m.leaves, i, face[0].head<2>(), face[1].head<2>()) &&
               has_cell_beside(m.leaves, k, face[0].head<2>(), face[1].head<2>());
      };
      out.drops.erase(std::partition(out.drops.begin() + static_cast<std::ptrdiff_t>(first), out.drops.end(), observed), out.drops.end());
    }
  }
}

}  // namespace

void add_drop_faces(const Polygon3d& a, const Eigen::Vector3d& normal_a, double offset_a, const Polygon3d& b,
                    const Eigen::Vector3d& normal_b, double offset_b, double max_step, std::vector<DropFace>& out) {
  // 1. The side they share: a line x = at (axis 0) or y = at (axis 1), over [s0, s1] along it.
  const double eps = 1e-9 * (1.0 + a[2].head<2>().cwiseAbs().maxCoeff());
  int axis = -1;
  double at = 0.0;
  for (int d = 0; d < 2 && axis < 0; ++d) {
    if (std::abs(a[2][d] - b[0][d]) <= eps) axis = d, at = a[2][d];
    else if (std::abs(a[0][d] - b[2][d]) <= eps) axis = d, at = a[0][d];
  }
  if (axis < 0) return;
  const int along = 1 - axis;
  const double s0 = std::max(a[0][along], b[0][along]), s1 = std::min(a[2][along], b[2][along]);
  if (s1 - s0 <= eps) return;
  // 2. Along it the planes' height difference is linear: the parts where it exceeds the step.
  const auto point = [&](double s) {
    Eigen::Vector2d p;
    p[axis] = at;
    p[along] = s;
    return p;
  };
  const auto height = [](const Eigen::Vector3d& n, double offset, const Eigen::Vector2d& p) { return plane_height(n, offset, p.x(), p.y()); };
  const auto difference = [&](double s) { return height(normal_a, offset_a, point(s)) - height(normal_b, offset_b, point(s)); };
  const double d0 = difference(s0), d1 = difference(s1);
  for (const double sign : {1.0, -1.0}) {  // a above b, then b above a
    const double e0 = sign * d0 - max_step, e1 = sign * d1 - max_step;
    if (e0 <= 0.0 && e1 <= 0.0) continue;
    const double cut = s0 + (s1 - s0) * e0 / (e0 - e1);  // where the drop is exactly the step
    const double from = e0 > 0.0 ? s0 : cut, to = e1 > 0.0 ? s1 : cut;
    // 3. The face from the upper plane down to the lower one.
    const auto& [nu, ou] = sign > 0.0 ? std::pair(normal_a, offset_a) : std::pair(normal_b, offset_b);
    const auto& [nl, ol] = sign > 0.0 ? std::pair(normal_b, offset_b) : std::pair(normal_a, offset_a);
    const Eigen::Vector2d p = point(from), q = point(to);
    out.push_back({Eigen::Vector3d(p.x(), p.y(), height(nu, ou, p)), Eigen::Vector3d(q.x(), q.y(), height(nu, ou, q)),
                   Eigen::Vector3d(q.x(), q.y(), height(nl, ol, q)), Eigen::Vector3d(p.x(), p.y(), height(nl, ol, p))});
  }
}

MergeResult merge_leaves(Leaves& leaves, const NavigableSpaceConfig& config) {
  Merge m(leaves, config);
  // 1. Algorithm 1: merge touching planar leaves whose cut polygons meet.
  unite_planar_leaves(m);
  // 2. Sparse leaves adopt the plane of a navigable neighbour they fit.
  adopt_sparse_leaves(m);
  // 3. Spaces: components with their patches, the too small ones left out.
  std::vector<Polygon3d> patches;
  std::vector<std::int32_t> space_of_root;
  std::vector<NavigableSpace> spaces = form_spaces(m, patches, space_of_root);
  // 4. Final classes of all leaves.
  classify_leaves(m, patches, space_of_root, spaces);
  // 5. The drops between touching navigable leaves.
  MergeResult out{std::move(spaces), {}};
  find_drops(m, out);
  return out;
}

}  // namespace navigable_detail
}  // namespace planemap
