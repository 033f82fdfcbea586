// Navigable space extraction (Sections III-IV of the 6D-SLAM navigable-space paper): leaves ->
// merge -> spaces with polygons -> obstacle mesh -> traversability grid; and the scan pipeline.

#include "planemap/navigable_space.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <unordered_map>

#include "navigable/navigable_detail.hpp"
#include "planemap/error.hpp"
#include "planemap/polygon.hpp"

namespace planemap {
namespace {

using Clock = std::chrono::steady_clock;
using navigable_detail::Leaves;

double ms_since(Clock::time_point start) { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); }

void require(bool ok, const std::string& what, double value) {
  if (!ok) throw InvalidArgument("NavigableSpaceConfig." + what + ", got " + std::to_string(value));
}

// Heights of a space's surface at x-y positions: the plane of the space leaf whose cells cover the
// position, else of the nearest such cell (boundary vertices lie on the space's cells).
class SpaceSurface {
 public:
  SpaceSurface(const Leaves& leaves, const NavigableSpace& space) : leaves_(leaves) {
    for (const std::int32_t l : space.leaves) {
      const auto i = static_cast<std::size_t>(l);
      for (std::uint32_t c = leaves.cell_begin[i]; c < leaves.cell_end[i]; ++c) {
        const Eigen::Vector3i& key = leaves.cells[c].key;
        leaf_of_column_.emplace(navigable_detail::pack_key(Eigen::Vector3i(key.x(), key.y(), 0)), l);
      }
    }
  }
  [[nodiscard]] Eigen::Vector3d lift(const Eigen::Vector2d& p) const {
    const double r = leaves_.resolution;
    const Eigen::Vector2i column(static_cast<int>(std::floor(p.x() / r)), static_cast<int>(std::floor(p.y() / r)));
    for (int radius = 0; radius <= 4; ++radius) {
      for (int dy = -radius; dy <= radius; ++dy) {
        for (int dx = -radius; dx <= radius; ++dx) {
          if (std::max(std::abs(dx), std::abs(dy)) != radius) continue;
          const auto it = leaf_of_column_.find(navigable_detail::pack_key(Eigen::Vector3i(column.x() + dx, column.y() + dy, 0)));
          if (it == leaf_of_column_.end()) continue;
          const NavigableLeaf& leaf = leaves_.leaves[static_cast<std::size_t>(it->second)];
          return {p.x(), p.y(), navigable_detail::plane_height(leaf.normal, leaf.offset, p.x(), p.y())};
        }
      }
    }
    const NavigableLeaf& leaf = leaves_.leaves[static_cast<std::size_t>(leaf_of_column_.begin()->second)];
    return {p.x(), p.y(), navigable_detail::plane_height(leaf.normal, leaf.offset, p.x(), p.y())};
  }
  [[nodiscard]] Polygon3d lift(const geometry::Ring2& ring) const {
    Polygon3d out;
    out.reserve(ring.size());
    for (const Eigen::Vector2d& p : ring) out.push_back(lift(p));
    return out;
  }

 private:
  const Leaves& leaves_;
  std::unordered_map<std::uint64_t, std::int32_t> leaf_of_column_;
};

// The space in the regions contract: a navigable surface is a height field, so its boundary is the
// alpha shape of its cells' means in x-y, decomposed into convex pieces there, each vertex lifted
// onto the surface below it.
PlanarRegion space_region(const Leaves& leaves, const NavigableSpace& space, const NavigableSpaceConfig& config) {
  PlanarRegion region;
  region.id = space.id;
  region.kind = "navigable";
  std::vector<Eigen::Vector2d> columns;
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero(), point_sum = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < space.leaves.size(); ++k) {
    const auto i = static_cast<std::size_t>(space.leaves[k]);
    const NavigableLeaf& leaf = leaves.leaves[i];
    const Polygon3d& patch = space.patches[k];
    if (patch.size() == 4) normal_sum += leaf.normal * (patch[1].x() - patch[0].x()) * (patch[2].y() - patch[1].y());
    point_sum += leaf.mean * static_cast<double>(leaf.num_points);
    region.num_points += leaf.num_points;
    for (std::uint32_t c = leaves.cell_begin[i]; c < leaves.cell_end[i]; ++c) columns.push_back(leaves.cells[c].mean.head<2>());
  }
  region.normal = normal_sum.norm() > 0.0 ? normal_sum.normalized() : Eigen::Vector3d::UnitZ();
  region.centroid = point_sum / std::max<double>(1.0, static_cast<double>(region.num_points));
  region.offset = region.normal.dot(region.centroid);
  const geometry::ConcaveHullResult hull = geometry::compute_concave_hull(columns, config.hull);
  if (hull.empty()) return region;
  const geometry::Polygon2& boundary = hull.boundary();
  const SpaceSurface surface(leaves, space);
  region.boundary = surface.lift(boundary.outer);
  for (const geometry::Ring2& hole : boundary.holes) region.holes.push_back(surface.lift(hole));
  // Area on the surface: the x-y area over the mean slope.
  region.area = geometry::area(boundary) / std::max(region.normal.z(), 1e-6);
  for (const geometry::Ring2& piece : geometry::decompose_convex(boundary, config.decomposition).pieces) {
    region.convex_polygons.push_back(surface.lift(piece));
  }
  return region;
}

// Whether the rays showed the cell at p empty: at or below one full miss (near misses, cells beside
// the hits, do not count).
bool seen_free(const OccupancyMap& map, const Eigen::Vector3d& p) {
  const std::optional<double> probability = map.probability(map.key_at(p));
  return probability && *probability <= map.config().prob_miss + 1e-6;
}

// Whether the rays went on through @p p: it lies in a free cell, and so does the point a cell
// behind it, away from the sensor (@p toward_sensor, unit). On a surface the cell behind is the
// surface or its shadow; the cell in front of a surface is free, and a face on a cell boundary (a
// facade at y = 7 m, 5 cm cells) puts the midpoints of half its triangles there.
bool seen_through(const OccupancyMap& map, const Eigen::Vector3d& p, const Eigen::Vector3d& toward_sensor) {
  return seen_free(map, p) && seen_free(map, p - map.resolution() * toward_sensor);
}

// Whether a triangle crosses space the rays showed empty: at its centroid or an edge's midpoint.
bool crosses_free_space(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                        const Eigen::Vector3d& toward_sensor) {
  for (const Eigen::Vector3d& p : {Eigen::Vector3d((a + b + c) / 3.0), Eigen::Vector3d(0.5 * (a + b)), Eigen::Vector3d(0.5 * (b + c)),
                                   Eigen::Vector3d(0.5 * (a + c))})
    if (seen_through(map, p, toward_sensor)) return true;
  return false;
}

// Whether a segment (a strip's pair) crosses space the rays showed empty: at its midpoint or its
// quarter points.
bool segment_crosses_free_space(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& toward_sensor) {
  for (const double t : {0.5, 0.75, 0.25})
    if (seen_through(map, a + t * (b - a), toward_sensor)) return true;
  return false;
}

// The middle of the gap between two runs of cells [lo1, hi1] and [lo2, hi2] (cell units), or of
// their overlap.
double gap_middle(int lo1, int hi1, int lo2, int hi2) {
  if (hi1 < lo2) return 0.5 * (hi1 + 1 + lo2);
  if (hi2 < lo1) return 0.5 * (hi2 + 1 + lo1);
  return 0.5 * (std::max(lo1, lo2) + std::min(hi1, hi2) + 1);
}

// The boxes of the groups of a planar leaf's cells that free space separates (each box of the
// groups' cubes, inside the leaf's cube): a planar leaf may hold two objects a gap apart (two
// barrel lids at one height), and one patch over both would bridge them. The cells are grouped in
// the plane's projection along its dominant axis (8-neighbours; two cells stacked along that axis
// are one) by one raster pass of union-find; two groups stay apart only where the rays saw the
// middle of the gap between them free (far scan lines on one facade have unknown cells between
// them, two lids free space).
void cell_group_boxes(const OccupancyMap& map, const Leaves& leaves, std::size_t i, navigable_detail::MeshScratch& scratch) {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& boxes = scratch.group_boxes;
  boxes.clear();
  const std::uint32_t begin = leaves.cell_begin[i], end = leaves.cell_end[i];
  Eigen::Vector3i lo = leaves.cells[begin].key, hi = lo;
  for (std::uint32_t c = begin; c < end; ++c) {
    lo = lo.cwiseMin(leaves.cells[c].key);
    hi = hi.cwiseMax(leaves.cells[c].key);
  }
  // 1. The cells in a dense 2D grid over their box, seen along the normal's dominant axis.
  Eigen::Index axis = 0;
  (void)leaves.leaves[i].normal.cwiseAbs().maxCoeff(&axis);
  const int u = axis == 0 ? 1 : 0, v = axis == 2 ? 1 : 2;
  const int width = hi[v] - lo[v] + 1, size = (hi[u] - lo[u] + 1) * width;
  const auto at = [&](const Eigen::Vector3i& k) { return (k[u] - lo[u]) * width + (k[v] - lo[v]); };
  std::vector<std::int32_t>& parent = scratch.group_parent;
  parent.assign(static_cast<std::size_t>(size), -1);
  std::int32_t filled = 0;
  for (std::uint32_t c = begin; c < end; ++c) {
    std::int32_t& p = parent[static_cast<std::size_t>(at(leaves.cells[c].key))];
    filled += p < 0 ? 1 : 0;
    p = at(leaves.cells[c].key);
  }
  if (filled == size) {  // every projected cell holds one: a single group (a wall seen up close)
    boxes.emplace_back(lo.cast<double>() * leaves.resolution, (hi.array() + 1).cast<double>().matrix() * leaves.resolution);
    return;
  }
  // 2. Union with the occupied neighbours already passed (the row above, the cell before).
  const auto root = [&](std::int32_t x) {
    while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  const int rows = size / width;
  for (int row = 0; row < rows; ++row) {
    for (int col = 0; col < width; ++col) {
      const std::int32_t x = row * width + col;
      if (parent[static_cast<std::size_t>(x)] < 0) continue;
      for (const auto& [dr, dc] : {std::pair{-1, -1}, std::pair{-1, 0}, std::pair{-1, 1}, std::pair{0, -1}}) {
        const int r = row + dr, k = col + dc;
        if (r < 0 || k < 0 || k >= width || parent[static_cast<std::size_t>(r * width + k)] < 0) continue;
        const std::int32_t a = root(x), b = root(r * width + k);
        if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
      }
    }
  }
  // 3. The box of each group's cells.
  std::vector<std::int32_t>& slot = scratch.group_slot;
  slot.assign(static_cast<std::size_t>(size), -1);
  std::vector<std::pair<Eigen::Vector3i, Eigen::Vector3i>>& keys = scratch.group_keys;
  keys.clear();
  for (std::uint32_t c = begin; c < end; ++c) {
    const Eigen::Vector3i& k = leaves.cells[c].key;
    std::int32_t& s = slot[static_cast<std::size_t>(root(at(k)))];
    if (s < 0) {
      s = static_cast<std::int32_t>(keys.size());
      keys.emplace_back(k, k);
    }
    keys[static_cast<std::size_t>(s)].first = keys[static_cast<std::size_t>(s)].first.cwiseMin(k);
    keys[static_cast<std::size_t>(s)].second = keys[static_cast<std::size_t>(s)].second.cwiseMax(k);
  }
  // 4. Groups joined unless the middle of the gap between their boxes, on the plane, was seen free.
  const NavigableLeaf& leaf = leaves.leaves[i];
  std::vector<std::int32_t>& joined = scratch.group_joined;
  joined.resize(keys.size());
  for (std::size_t g = 0; g < keys.size(); ++g) joined[g] = static_cast<std::int32_t>(g);
  const auto group_root = [&](std::int32_t g) {
    while (joined[static_cast<std::size_t>(g)] != g) g = joined[static_cast<std::size_t>(g)];
    return g;
  };
  for (std::size_t a = 0; a < keys.size(); ++a) {
    for (std::size_t b = a + 1; b < keys.size(); ++b) {
      const std::int32_t ra = group_root(static_cast<std::int32_t>(a)), rb = group_root(static_cast<std::int32_t>(b));
      if (ra == rb) continue;
      Eigen::Vector3d middle;
      for (const int w : {u, v}) middle[w] = leaves.resolution * gap_middle(keys[a].first[w], keys[a].second[w], keys[b].first[w], keys[b].second[w]);
      middle[axis] = (leaf.offset - leaf.normal[u] * middle[u] - leaf.normal[v] * middle[v]) / leaf.normal[axis];
      if (!seen_free(map, middle)) joined[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
    }
  }
  for (std::size_t g = 0; g < keys.size(); ++g) {
    const auto r = static_cast<std::size_t>(group_root(static_cast<std::int32_t>(g)));
    if (r == g) continue;
    keys[r].first = keys[r].first.cwiseMin(keys[g].first);
    keys[r].second = keys[r].second.cwiseMax(keys[g].second);
  }
  for (std::size_t g = 0; g < keys.size(); ++g) {
    if (joined[g] != static_cast<std::int32_t>(g)) continue;
    boxes.emplace_back(keys[g].first.cast<double>() * leaves.resolution, (keys[g].second.array() + 1).cast<double>().matrix() * leaves.resolution);
  }
}

// The points no triangle holds (far, sparse samples: scan lines farther apart than the edge bound)
// meshed among themselves with edges up to mesh_sparse_max_edge, each at most
// mesh_sparse_spacing_ratio times the spacing at both its ends (the distance to the nearest other
// sparse point: the next sample on the scan line), and none across free space; added to @p mesh.
void add_sparse_triangles(const OccupancyMap& map, const NavigableSpaceConfig& config, navigable_detail::MeshScratch& scratch,
                          TriangleMesh& mesh) {
  // 1. The points that are no triangle's vertex and have no other point within the spacing that
  //    only allows short edges (the first pass's neighbour lists, still in the scratch, tell):
  //    those lie beside the mesh, not on a far scan line.
  std::vector<char>& held = scratch.sparse_held;
  held.assign(mesh.vertices.size(), 0);
  for (const auto& t : mesh.triangles)
    for (const std::int32_t v : t) held[static_cast<std::size_t>(v)] = 1;
  const double close = config.mesh_max_edge / config.mesh_sparse_spacing_ratio;
  for (std::size_t m = 0; m + 1 < scratch.begin.size(); ++m) {
    char& h = held[scratch.order[m].input];
    if (scratch.duplicate[m] != 0) h = 1;  // its twin is the point
    for (std::uint32_t k = scratch.begin[m]; k < scratch.begin[m + 1] && h == 0; ++k)
      if ((scratch.points[scratch.neighbours[k]] - scratch.points[m]).squaredNorm() <= close * close) h = 1;
  }
  std::vector<Eigen::Vector3d>& sparse = scratch.sparse;
  std::vector<std::int32_t>& index = scratch.sparse_index;
  sparse.clear();
  index.clear();
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (held[v] != 0) continue;
    sparse.push_back(mesh.vertices[v]);
    index.push_back(static_cast<std::int32_t>(v));
  }
  if (sparse.size() < 3) return;
  // 2. Their Gabriel triangles with the long bound and the spacing rule; kept where they cross no free space.
  const TriangleMesh far = navigable_detail::gabriel_surface_mesh(sparse, config.mesh_sparse_max_edge, config.mesh_min_angle_deg, scratch,
                                                                  {.spacing_ratio = config.mesh_sparse_spacing_ratio, .min_edge = config.mesh_max_edge});
  const double short_sq = config.mesh_max_edge * config.mesh_max_edge;
  for (const auto& t : far.triangles) {
    const Eigen::Vector3d& a = sparse[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = sparse[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = sparse[static_cast<std::size_t>(t[2])];
    const bool long_edge = (b - a).squaredNorm() > short_sq || (c - b).squaredNorm() > short_sq || (a - c).squaredNorm() > short_sq;
    const std::array<std::int32_t, 3> ids{index[static_cast<std::size_t>(t[0])], index[static_cast<std::size_t>(t[1])], index[static_cast<std::size_t>(t[2])]};
    if (long_edge) {
      Eigen::Vector3d view = Eigen::Vector3d::Zero();
      for (const std::int32_t v : ids) view += scratch.input_view[static_cast<std::size_t>(v)];
      if (crosses_free_space(map, a, b, c, view.normalized())) continue;
    }
    mesh.triangles.push_back(ids);
  }
}

// Eq. 1 where it is needed: planar obstacle leaves (walls, steep faces, ceilings) are meshed by their
// plane's cut polygon, clipped to each group of their cells (cell_group_boxes()) grown by half a
// cell (a Delaunay triangulation of coplanar points is degenerate and slow); the points of the
// others (one mean per cell, noise averaged) are meshed by their Gabriel facets (the Delaunay facets
// delaunay_surface_mesh() keeps, found locally), and those no facet holds by add_sparse_triangles();
// the boundary edges of these triangles are then extended by mesh_boundary_extension cells, as
// the patches are grown, to the outline the cells sample, and the points still in no triangle
// (lone scan lines, columns) get strips as wide along their lines.
TriangleMesh obstacle_mesh(const OccupancyMap& map, const Leaves& leaves, const NavigableSpaceConfig& config, navigable_detail::MeshScratch& scratch,
                           NavigableSpaceResult& result) {
  std::vector<Eigen::Vector3d>& points = scratch.input;
  std::vector<Eigen::Vector3d>& views = scratch.input_view;
  points.clear();
  views.clear();
  std::size_t obstacle_cells = 0;
  for (std::size_t i = 0; i < leaves.leaves.size(); ++i)
    if (leaves.leaves[i].cls == LeafClass::kObstacle) obstacle_cells += leaves.cell_end[i] - leaves.cell_begin[i];
  result.obstacle_points.reserve(obstacle_cells);
  TriangleMesh patches;
  for (std::size_t i = 0; i < leaves.leaves.size(); ++i) {
    const NavigableLeaf& leaf = leaves.leaves[i];
    if (leaf.cls != LeafClass::kObstacle) continue;
    for (std::uint32_t c = leaves.cell_begin[i]; c < leaves.cell_end[i]; ++c) result.obstacle_points.push_back(leaves.cells[c].mean);
    if (!leaf.planar) {
      for (std::uint32_t c = leaves.cell_begin[i]; c < leaves.cell_end[i]; ++c) {
        points.push_back(leaves.cells[c].mean);
        views.push_back(leaves.cells[c].view_sum.normalized());
      }
      continue;
    }
    // One patch per group of cells that free space separates, grown by half a cell on every side,
    // so that the patches of two faces reach into the edge between them (whose cells are not
    // planar) instead of stopping short of it, and a square patch of a round lid reaches no
    // neighbour a gap away.
    const double r = 0.5 * leaves.resolution;
    const Eigen::Vector3d corner = leaves.lower_corner(leaf).array() - r;
    const Polygon3d cube_cut = cube_plane_cut(corner, leaves.edge(leaf.level) + 2 * r, leaf.normal, leaf.offset);
    cell_group_boxes(map, leaves, i, scratch);
    for (auto [lo, hi] : scratch.group_boxes) {
      const Polygon3d cut = clip_to_box(cube_cut, (lo.array() - r).matrix(), (hi.array() + r).matrix());
      if (cut.size() < 3) continue;
      ++result.num_obstacle_patches;
      const auto first = static_cast<std::int32_t>(patches.vertices.size());
      patches.vertices.insert(patches.vertices.end(), cut.begin(), cut.end());
      for (std::int32_t k = 1; k + 1 < static_cast<std::int32_t>(cut.size()); ++k) patches.triangles.push_back({first, first + k, first + k + 1});
    }
  }
  result.num_obstacle_points = points.size();
  TriangleMesh mesh = navigable_detail::gabriel_surface_mesh(points, config.mesh_max_edge, config.mesh_min_angle_deg, scratch);
  if (config.mesh_sparse_max_edge > config.mesh_max_edge) add_sparse_triangles(map, config, scratch, mesh);
  if (config.mesh_boundary_extension > 0.0) {
    const double reach = config.mesh_boundary_extension * leaves.resolution;
    navigable_detail::extend_boundary_edges(reach, scratch, mesh);
    // Strips longer than the 9 cm bound follow the sparse pass's rules: the spacing at both ends
    // and no free space crossed.
    const navigable_detail::LongStrips long_strips{
        .max_edge = config.mesh_sparse_max_edge,
        .spacing_ratio = config.mesh_sparse_spacing_ratio,
        .keep = [&](std::uint32_t i, std::uint32_t j) {
          const Eigen::Vector3d &a = mesh.vertices[i], &b = mesh.vertices[j];
          return !segment_crosses_free_space(map, a, b, (scratch.input_view[i] + scratch.input_view[j]).normalized());
        }};
    navigable_detail::add_line_strips(points.size(), config.mesh_max_edge, reach, scratch, mesh, long_strips);
  }
  const auto offset = static_cast<std::int32_t>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), patches.vertices.begin(), patches.vertices.end());
  for (const auto& t : patches.triangles) mesh.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  return mesh;
}

// The drops between navigable patches join the mesh, each quad as two triangles.
void add_drops(const std::vector<navigable_detail::DropFace>& drops, NavigableSpaceResult& result) {
  TriangleMesh& mesh = result.obstacle_mesh;
  for (const navigable_detail::DropFace& face : drops) {
    const auto first = static_cast<std::int32_t>(mesh.vertices.size());
    mesh.vertices.insert(mesh.vertices.end(), face.begin(), face.end());
    mesh.triangles.push_back({first, first + 1, first + 2});
    mesh.triangles.push_back({first, first + 2, first + 3});
  }
  result.num_drop_faces = drops.size();
}

}  // namespace

void NavigableSpaceConfig::validate() const {
  map.validate();
  flying_points.validate();
  require(leaf_levels >= 0 && leaf_levels <= 6, "leaf_levels must be in [0, 6]", leaf_levels);
  require(max_plane_mse > 0.0 && std::isfinite(max_plane_mse), "max_plane_mse must be > 0 m^2", max_plane_mse);
  require(max_cell_distance > 0.0 && std::isfinite(max_cell_distance), "max_cell_distance must be > 0 m", max_cell_distance);
  require(min_leaf_points >= 3, "min_leaf_points must be >= 3", min_leaf_points);
  require(min_leaf_spread >= 0.0 && min_leaf_spread < 1.0, "min_leaf_spread must be in [0, 1)", min_leaf_spread);
  require(max_slope_deg >= 0.0 && max_slope_deg < 90.0, "max_slope_deg must be in [0, 90)", max_slope_deg);
  require(max_step_height >= 0.0 && std::isfinite(max_step_height), "max_step_height must be >= 0 m", max_step_height);
  require(face_tolerance >= 0.0 && std::isfinite(face_tolerance), "face_tolerance must be >= 0 m", face_tolerance);
  require(min_space_area >= 0.0 && std::isfinite(min_space_area), "min_space_area must be >= 0 m^2", min_space_area);
  require(sparse_obstacle_height >= 0.0 && std::isfinite(sparse_obstacle_height), "sparse_obstacle_height must be >= 0 m", sparse_obstacle_height);
  require(mesh_max_edge > 0.0 && std::isfinite(mesh_max_edge), "mesh_max_edge must be > 0 m", mesh_max_edge);
  require(mesh_sparse_max_edge >= 0.0 && std::isfinite(mesh_sparse_max_edge), "mesh_sparse_max_edge must be >= 0 m", mesh_sparse_max_edge);
  require(mesh_sparse_spacing_ratio >= 1.0 && std::isfinite(mesh_sparse_spacing_ratio), "mesh_sparse_spacing_ratio must be >= 1",
          mesh_sparse_spacing_ratio);
  require(mesh_min_angle_deg >= 0.0 && mesh_min_angle_deg < 60.0, "mesh_min_angle_deg must be in [0, 60)", mesh_min_angle_deg);
  require(mesh_boundary_extension >= 0.0 && mesh_boundary_extension <= 2.0, "mesh_boundary_extension must be in [0, 2] cells",
          mesh_boundary_extension);
  require(hull.alpha_radius > 0.0 && std::isfinite(hull.alpha_radius), "hull.alpha_radius must be > 0 m", hull.alpha_radius);
  require(grid_resolution > 0.0 && std::isfinite(grid_resolution), "grid_resolution must be > 0 m", grid_resolution);
  require(robot_height > 0.0 && std::isfinite(robot_height), "robot_height must be > 0 m", robot_height);
}

// The plane crosses the cube where its 12 edges change side; the crossings, sorted by angle around
// their centroid, are the cut polygon (p1..p4 in the paper; 3 to 6 in general).
Polygon3d cube_plane_cut(const Eigen::Vector3d& lo, double edge, const Eigen::Vector3d& normal, double offset) {
  const double length = normal.norm();
  if (!(edge > 0.0) || !(length > 0.0) || !lo.allFinite() || !std::isfinite(offset)) return {};
  const Eigen::Vector3d n = normal / length;
  const double d = offset / length;
  std::array<Eigen::Vector3d, 8> corner;
  std::array<double, 8> side{};
  for (int c = 0; c < 8; ++c) {
    corner[static_cast<std::size_t>(c)] = lo + edge * Eigen::Vector3d((c >> 2) & 1, (c >> 1) & 1, c & 1);
    side[static_cast<std::size_t>(c)] = n.dot(corner[static_cast<std::size_t>(c)]) - d;
  }
  const double eps = 1e-12 * std::max(1.0, lo.cwiseAbs().maxCoeff() + edge);
  Polygon3d points;
  const auto add = [&](const Eigen::Vector3d& p) {
    for (const Eigen::Vector3d& q : points)
      if ((q - p).norm() <= 1e-9 * edge) return;
    points.push_back(p);
  };
  for (int a = 0; a < 8; ++a) {
    for (int bit = 0; bit < 3; ++bit) {
      const int b = a | (1 << bit);
      if (b == a) continue;  // each edge once: from the corner with the bit clear
      const double sa = side[static_cast<std::size_t>(a)], sb = side[static_cast<std::size_t>(b)];
      if (std::abs(sa) <= eps) add(corner[static_cast<std::size_t>(a)]);
      if (std::abs(sb) <= eps) add(corner[static_cast<std::size_t>(b)]);
      if ((sa < -eps && sb > eps) || (sa > eps && sb < -eps)) {
        add(corner[static_cast<std::size_t>(a)] + sa / (sa - sb) * (corner[static_cast<std::size_t>(b)] - corner[static_cast<std::size_t>(a)]));
      }
    }
  }
  if (points.size() < 3) return {};
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  const Eigen::Vector3d u = n.unitOrthogonal();
  const Eigen::Vector3d v = n.cross(u);
  std::sort(points.begin(), points.end(), [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
    return std::atan2(v.dot(p - centre), u.dot(p - centre)) < std::atan2(v.dot(q - centre), u.dot(q - centre));
  });
  return points;
}

Polygon3d clip_to_box(const Polygon3d& polygon, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Polygon3d current = polygon;
  for (int axis = 0; axis < 3; ++axis) {
    for (const bool upper : {false, true}) {
      const double bound = upper ? hi[axis] : lo[axis];
      const auto inside = [&](const Eigen::Vector3d& p) { return upper ? p[axis] <= bound : p[axis] >= bound; };
      Polygon3d next;
      for (std::size_t k = 0; k < current.size(); ++k) {
        const Eigen::Vector3d& a = current[k];
        const Eigen::Vector3d& b = current[(k + 1) % current.size()];
        if (inside(a)) next.push_back(a);
        if (inside(a) != inside(b)) next.push_back(a + (bound - a[axis]) / (b[axis] - a[axis]) * (b - a));
      }
      current = std::move(next);
      if (current.size() < 3) return {};
    }
  }
  return current;
}

NavigableSpaceWorkspace::NavigableSpaceWorkspace() : buffers_(std::make_unique<Buffers>()) {}
NavigableSpaceWorkspace::~NavigableSpaceWorkspace() = default;
NavigableSpaceWorkspace::NavigableSpaceWorkspace(NavigableSpaceWorkspace&&) noexcept = default;
NavigableSpaceWorkspace& NavigableSpaceWorkspace::operator=(NavigableSpaceWorkspace&&) noexcept = default;

NavigableSpaceResult extract_navigable_space(const OccupancyMap& map, const NavigableSpaceConfig& config) {
  NavigableSpaceWorkspace workspace;
  return extract_navigable_space(map, config, workspace);
}

NavigableSpaceResult extract_navigable_space(const OccupancyMap& map, const NavigableSpaceConfig& config, NavigableSpaceWorkspace& workspace) {
  config.validate();
  if (std::abs(map.resolution() - config.map.resolution) > 1e-12 * config.map.resolution) {
    throw InvalidArgument("navigable space: config.map.resolution " + std::to_string(config.map.resolution) + " m differs from the map's " +
                          std::to_string(map.resolution()) + " m");
  }
  NavigableSpaceResult result;
  auto& timings = result.document.timings_ms;
  const auto start = Clock::now();
  // 1-2. Octree leaves with their least-squares planes and the MSE planarity test (eqs. 2-3).
  auto stage = Clock::now();
  NavigableSpaceWorkspace::Buffers& buffers = workspace.buffers();
  Leaves& leaves = buffers.leaves;
  navigable_detail::build_leaves(map, config, leaves, buffers.leaf_scratch);
  timings["leaves"] = ms_since(stage);
  // 3. Algorithm 1: merge touching planar leaves into navigable spaces.
  stage = Clock::now();
  navigable_detail::MergeResult merged = navigable_detail::merge_leaves(leaves, config);
  result.spaces = std::move(merged.spaces);
  timings["merge"] = ms_since(stage);
  // Spaces in the regions contract.
  stage = Clock::now();
  for (const NavigableSpace& space : result.spaces) {
    PlanarRegion region = space_region(leaves, space, config);
    if (!region.boundary.empty()) result.document.regions.push_back(std::move(region));
  }
  timings["polygons"] = ms_since(stage);
  // 4. Eq. 1: the obstacle mesh over the points of every other leaf.
  stage = Clock::now();
  result.obstacle_mesh = obstacle_mesh(map, leaves, config, buffers.mesh_scratch, result);
  add_drops(merged.drops, result);
  timings["mesh"] = ms_since(stage);
  // 5. The 2D traversability grid.
  stage = Clock::now();
  result.grid = navigable_detail::build_grid(leaves, result.spaces, merged.drops, config);
  timings["grid"] = ms_since(stage);
  result.leaves = leaves.leaves;  // a copy: the workspace keeps its buffer
  timings["total"] = ms_since(start);
  return result;
}

std::vector<std::int32_t> navigable_labels(const NavigableSpaceResult& result, const OccupancyMap& map, const PointCloud& cloud,
                                           const Eigen::Isometry3d& T_map_cloud) {
  int top_level = 0;
  for (const NavigableLeaf& leaf : result.leaves) top_level = std::max(top_level, leaf.level);
  std::vector<std::unordered_map<std::uint64_t, std::int32_t>> space_of_leaf(static_cast<std::size_t>(top_level + 1));
  for (const NavigableLeaf& leaf : result.leaves)
    if (leaf.space >= 0) space_of_leaf[static_cast<std::size_t>(leaf.level)].emplace(navigable_detail::pack_key(leaf.key), leaf.space);
  std::vector<std::int32_t> labels(cloud.size(), -1);
  const Eigen::Isometry3d T_map_points = T_map_cloud * Eigen::Translation3d(cloud.origin);
  for (const std::size_t i : finite_indices(cloud)) {
    const Eigen::Vector3i cell = map.key_at(T_map_points * cloud.points[i].cast<double>());
    if (cell.cwiseAbs().maxCoeff() >= navigable_detail::kKeyLimit) continue;
    for (int level = 0; level <= top_level; ++level) {  // the leaf holding the cell is the cell or an ancestor
      const auto& level_map = space_of_leaf[static_cast<std::size_t>(level)];
      const auto it = level_map.find(navigable_detail::pack_key(Eigen::Vector3i(cell.x() >> level, cell.y() >> level, cell.z() >> level)));
      if (it == level_map.end()) continue;
      labels[i] = it->second;
      break;
    }
  }
  return labels;
}

NavigableSpacePipeline::NavigableSpacePipeline(const NavigableSpaceConfig& config) : config_((config.validate(), config)), map_(config.map) {}

NavigableSpaceUpdate NavigableSpacePipeline::update(const PointCloud& cloud, const Eigen::Isometry3d& T_map_cloud) {
  cloud.check_consistent();
  const auto start = Clock::now();
  // The scan into the map: hits, misses and near misses along each ray.
  const std::vector<std::size_t> kept = config_.use_flying_point_filter && cloud.is_organized()
                                            ? flying_point_filter_indices(cloud, config_.flying_points)
                                            : finite_indices(cloud);
  const MapFrameScan scan = to_map_frame(cloud, kept, T_map_cloud, config_.map.resolution, "navigable space");
  if (!scan.points.empty()) (void)map_.insert(scan.points, scan.sensor.cast<float>());
  const double map_ms = ms_since(start);

  NavigableSpaceUpdate update;
  update.result = extract_navigable_space(map_, config_, workspace_);
  update.result.document.timings_ms["map"] = map_ms;
  update.labels = navigable_labels(update.result, map_, cloud, T_map_cloud);
  update.result.document.timings_ms["total"] = ms_since(start);
  return update;
}

}  // namespace planemap
