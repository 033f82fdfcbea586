// The legged-locomotion and indoor scenes: stairs, cinder blocks, stepping stones, mixed obstacles,
// a room. Geometry is fixed (independent of the seed) so ground truth is reproducible.

#include <cmath>
#include <numbers>
#include <string>

#include "scene.hpp"

namespace planemap::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Stairs: six steps like a building's stairs, the last one a landing.
constexpr int kNumSteps = 6;
constexpr double kStepRise = 0.18;
constexpr double kStepRun = 0.28;
constexpr double kLandingRun = 1.0;
constexpr double kStairWidth = 1.2;

// DRC cinder blocks: 0.4 x 0.2 m tops, layers of 0.15 m, tilted ones at 15 degrees.
constexpr double kBlockLong = 0.4;
constexpr double kBlockShort = 0.2;
constexpr double kBlockGap = 0.02;
constexpr double kBlockLayer = 0.15;
constexpr double kBlockTiltDeg = 15.0;
constexpr int kBlockRows = 8;
constexpr int kBlockColumns = 4;

// A vertical rectangle in the plane x = const, spanning [y0, y1] x [z0, z1], facing +x or -x.
std::vector<Eigen::Vector3d> rect_x(double x, double y0, double y1, double z0, double z1, bool facing_plus) {
  if (facing_plus) return {{x, y0, z0}, {x, y1, z0}, {x, y1, z1}, {x, y0, z1}};
  return {{x, y0, z0}, {x, y0, z1}, {x, y1, z1}, {x, y1, z0}};
}

// A vertical rectangle in the plane y = const, spanning [x0, x1] x [z0, z1], facing +y or -y.
std::vector<Eigen::Vector3d> rect_y(double y, double x0, double x1, double z0, double z1, bool facing_plus) {
  if (facing_plus) return {{x0, y, z0}, {x0, y, z1}, {x1, y, z1}, {x1, y, z0}};
  return {{x0, y, z0}, {x1, y, z0}, {x1, y, z1}, {x0, y, z1}};
}

// A horizontal rectangle at height z, facing up or down.
std::vector<Eigen::Vector3d> rect_z(double z, double x0, double x1, double y0, double y1, bool facing_up) {
  if (facing_up) return {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
  return {{x0, y0, z}, {x0, y1, z}, {x1, y1, z}, {x1, y0, z}};
}

// A rectangle footprint of size (lx, ly) centred on c, rotated by yaw, CCW from above.
std::vector<Eigen::Vector2d> rotated_rect(const Eigen::Vector2d& c, double lx, double ly, double yaw) {
  const Eigen::Rotation2Dd r(yaw);
  std::vector<Eigen::Vector2d> out;
  for (const auto& corner : {Eigen::Vector2d(-lx, -ly), Eigen::Vector2d(lx, -ly), Eigen::Vector2d(lx, ly),
                             Eigen::Vector2d(-lx, ly)}) {
    out.push_back(c + r * (0.5 * corner));
  }
  return out;
}

// A regular polygon footprint with n corners, CCW from above.
std::vector<Eigen::Vector2d> regular_polygon(const Eigen::Vector2d& c, double radius, int n, double yaw) {
  std::vector<Eigen::Vector2d> out;
  for (int k = 0; k < n; ++k) {
    const double a = yaw + 2.0 * std::numbers::pi * k / n;
    out.emplace_back(c.x() + radius * std::cos(a), c.y() + radius * std::sin(a));
  }
  return out;
}

// The unit normal of a top tilted by angle about the x axis (roll) or the y axis (pitch).
Eigen::Vector3d tilted_normal(double angle, bool about_x) {
  return about_x ? Eigen::Vector3d(0.0, -std::sin(angle), std::cos(angle))
                 : Eigen::Vector3d(std::sin(angle), 0.0, std::cos(angle));
}

// Four table legs as thin cylinders under a top spanning [x0, x1] x [y0, y1] at height h.
void add_table(SceneBuilder& b, const std::string& name, double x0, double x1, double y0, double y1, double h) {
  b.add_box(name + " top", {x0, y0, h - 0.04}, {x1, y1, h}, true, 0.6F);
  const double inset = 0.06;
  int k = 0;
  for (const double x : {x0 + inset, x1 - inset}) {
    for (const double y : {y0 + inset, y1 - inset}) {
      b.begin_object(name + " leg " + std::to_string(k++));
      b.add_cylinder({x, y, 0.0}, Eigen::Vector3d::UnitZ(), h - 0.04, 0.025, 0.4F);
    }
  }
}

}  // namespace

void add_stairs(SceneBuilder& b, const Eigen::Vector2d& origin) {
  // Each step is a solid block from the ground to its tread; only its visible faces are faces:
  // the tread, the riser above the previous tread, both sides and, for the landing, the back.
  const double y0 = origin.y();
  const double y1 = origin.y() + kStairWidth;
  double xs = origin.x();
  for (int i = 0; i < kNumSteps; ++i) {
    const bool landing = i == kNumSteps - 1;
    const double xe = xs + (landing ? kLandingRun : kStepRun);
    const double h = (i + 1) * kStepRise;
    const std::string name = landing ? std::string("landing") : "stair " + std::to_string(i + 1);
    b.add_face(name + " tread", rect_z(h, xs, xe, y0, y1, true), 0.55F);
    b.add_face(name + " riser", rect_x(xs, y0, y1, i * kStepRise, h, false), 0.5F);
    b.add_face(name + " left side", rect_y(y0, xs, xe, 0.0, h, false), 0.5F);
    b.add_face(name + " right side", rect_y(y1, xs, xe, 0.0, h, true), 0.5F);
    if (landing) b.add_face(name + " back", rect_x(xe, y0, y1, 0.0, h, true), 0.5F);
    xs = xe;
  }
}

void add_cinder_field(SceneBuilder& b, const Eigen::Vector2d& origin) {
  // Rows of blocks (long side across the walking direction x) rising and falling like a DRC field.
  const int layers[kBlockRows] = {1, 1, 2, 2, 3, 2, 2, 1};
  for (int row = 0; row < kBlockRows; ++row) {
    for (int col = 0; col < kBlockColumns; ++col) {
      const Eigen::Vector2d c(origin.x() + row * (kBlockShort + kBlockGap) + 0.5 * kBlockShort,
                              origin.y() + col * (kBlockLong + kBlockGap) + 0.5 * kBlockLong);
      const double h = layers[row] * kBlockLayer + (col % 2 == 1 ? 0.03 : 0.0);
      // A third of the blocks are tilted, alternately about the short and the long axis.
      const bool tilted = (row + col) % 3 == 1;
      const double sign = col % 2 == 0 ? 1.0 : -1.0;
      const Eigen::Vector3d normal =
          tilted ? tilted_normal(sign * kBlockTiltDeg * kDeg, row % 2 == 0) : Eigen::Vector3d::UnitZ();
      const std::string name = "block " + std::to_string(row * kBlockColumns + col) + (tilted ? " tilted" : "");
      b.add_prism(name, rotated_rect(c, kBlockShort, kBlockLong, 0.0), 0.0, {c.x(), c.y(), h}, normal, false, 0U,
                  0.45F);
    }
  }
}

void add_stones(SceneBuilder& b, const Eigen::Vector2d& origin) {
  // Two staggered lines of stones with varying shape, height and yaw; a few with tilted tops.
  for (int k = 0; k < 12; ++k) {
    const bool left = k % 2 == 0;
    const Eigen::Vector2d c(origin.x() + 0.2 * k, origin.y() + (left ? 0.27 : -0.27));
    const double height = 0.08 + 0.04 * ((k * 5) % 8);
    const double yaw = (17.0 * k) * kDeg;
    const double radius = 0.15 + 0.01 * ((k * 3) % 5);
    std::vector<Eigen::Vector2d> footprint;
    if (k % 3 == 0) {
      footprint = rotated_rect(c, 1.4 * radius, 1.2 * radius, yaw);
    } else {
      footprint = regular_polygon(c, radius, k % 3 == 1 ? 5 : 6, yaw);
    }
    const Eigen::Vector3d normal = k % 4 == 1 ? tilted_normal(8.0 * kDeg, k % 8 == 1) : Eigen::Vector3d::UnitZ();
    b.add_prism("stone " + std::to_string(k), footprint, 0.0, {c.x(), c.y(), height}, normal, false, 0U, 0.4F);
  }
}

void add_mixed(SceneBuilder& b) {
  // A ramp up to a platform (the side where they meet is inside), a wall, barrels and a table.
  const double ramp_height = 0.4;
  const Eigen::Vector3d ramp_normal = Eigen::Vector3d(-ramp_height, 0.0, 2.0).normalized();
  b.add_prism("ramp", {{0.0, -2.0}, {2.0, -2.0}, {2.0, -0.8}, {0.0, -0.8}}, 0.0, {2.0, -2.0, ramp_height},
              ramp_normal, false, 1U << 1U, 0.5F);
  b.add_prism("platform", {{2.0, -2.0}, {3.0, -2.0}, {3.0, -0.8}, {2.0, -0.8}}, 0.0, {3.0, -2.0, ramp_height},
              Eigen::Vector3d::UnitZ(), false, 1U << 3U, 0.5F);
  b.add_box("wall", {3.3, -1.5, 0.0}, {3.5, 1.5, 1.5}, false, 0.6F);
  const Eigen::Vector2d barrels[] = {{0.5, 0.6}, {1.1, 0.95}, {0.7, 1.6}};
  constexpr double kBarrelHeight = 0.88, kBarrelRadius = 0.29;
  for (int k = 0; k < 3; ++k) {
    b.begin_object("barrel " + std::to_string(k));
    b.add_cylinder({barrels[k].x(), barrels[k].y(), 0.0}, Eigen::Vector3d::UnitZ(), kBarrelHeight, kBarrelRadius, 0.35F);
    // The lid is flat and a foot can stand on it: a face of its own. A 64-gon 0.1 mm above the
    // cylinder's cap that circumscribes it (0.35 mm wider at its corners), so every ray that would
    // reach the cap hits the lid.
    constexpr int kLidCorners = 64;
    std::vector<Eigen::Vector3d> lid;
    for (const Eigen::Vector2d& q : regular_polygon(barrels[k], kBarrelRadius / std::cos(std::numbers::pi / kLidCorners), kLidCorners, 0.0)) {
      lid.emplace_back(q.x(), q.y(), kBarrelHeight + 1e-4);
    }
    b.add_face("barrel " + std::to_string(k) + " top", lid, 0.35F);
  }
  add_table(b, "table", 1.8, 3.0, 0.3, 1.1, 0.76);
}

void add_room(SceneBuilder& b) {
  // An 8 x 6 x 2.8 m room: floor and ceiling, four walls facing inward.
  const double hx = 4.0;
  const double hy = 3.0;
  const double hz = 2.8;
  b.add_face("floor", rect_z(0.0, -hx, hx, -hy, hy, true), 0.35F);
  b.add_face("ceiling", rect_z(hz, -hx, hx, -hy, hy, false), 0.7F);
  b.add_face("wall east", rect_x(hx, -hy, hy, 0.0, hz, false), 0.65F);
  b.add_face("wall west", rect_x(-hx, -hy, hy, 0.0, hz, true), 0.65F);
  b.add_face("wall north", rect_y(hy, -hx, hx, 0.0, hz, false), 0.65F);
  b.add_face("wall south", rect_y(-hy, -hx, hx, 0.0, hz, true), 0.65F);
  // Furniture: a table, boxes (one stacked, one turned), a shelf against the east wall.
  add_table(b, "table", 1.2, 2.4, 1.5, 2.3, 0.75);
  b.add_box("box 0", {-3.6, -1.3, 0.0}, {-3.0, -0.8, 0.4}, false, 0.5F);
  b.add_box("box 1", {-3.5, -1.25, 0.4}, {-3.1, -0.9, 0.7}, false, 0.5F);
  b.add_prism("box 2", rotated_rect({-2.4, 0.5}, 0.6, 0.45, 20.0 * kDeg), 0.0, {-2.4, 0.5, 0.5},
              Eigen::Vector3d::UnitZ(), false, 0U, 0.5F);
  b.add_box("shelf left panel", {3.6, -1.0, 0.0}, {3.98, -0.98, 1.8}, false, 0.55F);
  b.add_box("shelf right panel", {3.6, -0.02, 0.0}, {3.98, 0.0, 1.8}, false, 0.55F);
  for (int k = 0; k < 4; ++k) {
    const double z = 0.3 + 0.5 * k;
    b.add_box("shelf board " + std::to_string(k), {3.6, -0.975, z - 0.02}, {3.98, -0.025, z}, true, 0.55F);
  }
}

}  // namespace planemap::sim
