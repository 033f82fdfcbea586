// PointCloud -> the fields a file stores, as one little-endian array-of-structures buffer.
// Every writer goes through make_layout() and encode_points(), so all formats agree on names and
// types.
#include <set>
#include <string>
#include <utility>

#include "io/io_detail.hpp"
#include "planemap/error.hpp"

namespace planemap::io_detail {
namespace {

void add_field(OutLayout& layout, std::string name, ScalarType type, FieldRole role, const ExtraField* extra = nullptr,
               int count = 1, int extra_byte = -1) {
  OutField field;
  field.name = std::move(name);
  field.type = type;
  field.count = count;
  field.role = role;
  field.extra = extra;
  field.extra_byte = extra_byte;
  field.offset = layout.point_step;
  layout.point_step += field.bytes();
  layout.fields.push_back(std::move(field));
}

// An extra field must survive being written and read back as the same extra field.
void check_extra_field(const ExtraField& extra, const std::set<std::string>& taken, ScalarType& type) {
  const std::string what = "extra field '" + extra.name + "'";
  if (extra.name.empty()) throw InvalidArgument("an extra field has an empty name");
  if (extra.name.find_first_of(" \t\r\n,") != std::string::npos) {
    throw InvalidArgument(what + " has white space or a comma in its name");
  }
  if (taken.count(extra.name) > 0) {
    throw InvalidArgument(what + " is written twice or clashes with a field planemap writes");
  }
  const FieldRole role = role_of(extra.name);
  if (role == FieldRole::kPadding || (role != FieldRole::kExtra && extra.count == 1)) {
    throw InvalidArgument(what + " has the name of a field planemap interprets; it would not read back as extra");
  }
  if (!scalar_type_from_pcd(extra.type, extra.size, type)) {
    throw InvalidArgument(what + " has an unknown type " + std::string(1, extra.type) + " with size " +
                          std::to_string(extra.size));
  }
  if (extra.count < 1) throw InvalidArgument(what + " has count " + std::to_string(extra.count));
}

template <typename T, typename Get>
void store_column(Bytes& buffer, const OutLayout& layout, const OutField& field, std::size_t n, Get get) {
  std::uint8_t* p = buffer.data() + field.offset;
  for (std::size_t i = 0; i < n; ++i, p += layout.point_step) {
    const T value = get(i);
    std::memcpy(p, &value, sizeof(T));
  }
}

void store_coordinate(const PointCloud& cloud, const OutLayout& layout, const OutField& field, int axis,
                      Bytes& buffer) {
  const std::size_t n = cloud.size();
  if (layout.world_xyz) {
    const double shift = cloud.origin[axis];
    store_column<double>(buffer, layout, field, n,
                         [&](std::size_t i) { return shift + static_cast<double>(cloud.points[i][axis]); });
  } else {
    store_column<float>(buffer, layout, field, n, [&](std::size_t i) { return cloud.points[i][axis]; });
  }
}

void store_extra(const OutLayout& layout, const OutField& field, std::size_t n, Bytes& buffer) {
  const std::size_t bytes = field.bytes();
  const std::uint8_t* src = field.extra->data.data();
  if (field.extra_byte >= 0) {  // one channel of a packed colour
    const std::size_t stride = field.extra->bytes_per_point();
    src += field.extra_byte;
    std::uint8_t* dst = buffer.data() + field.offset;
    for (std::size_t i = 0; i < n; ++i, src += stride, dst += layout.point_step) *dst = *src;
    return;
  }
  std::uint8_t* dst = buffer.data() + field.offset;
  for (std::size_t i = 0; i < n; ++i, src += bytes, dst += layout.point_step) std::memcpy(dst, src, bytes);
}

void store_field(const PointCloud& cloud, const OutLayout& layout, const OutField& field, Bytes& buffer) {
  const std::size_t n = cloud.size();
  switch (field.role) {
    case FieldRole::kX: store_coordinate(cloud, layout, field, 0, buffer); return;
    case FieldRole::kY: store_coordinate(cloud, layout, field, 1, buffer); return;
    case FieldRole::kZ: store_coordinate(cloud, layout, field, 2, buffer); return;
    case FieldRole::kIntensity:
      store_column<float>(buffer, layout, field, n, [&](std::size_t i) { return cloud.intensity[i]; });
      return;
    case FieldRole::kRing:
      store_column<std::uint16_t>(buffer, layout, field, n, [&](std::size_t i) { return cloud.ring[i]; });
      return;
    case FieldRole::kTime:
      store_column<float>(buffer, layout, field, n, [&](std::size_t i) { return cloud.time[i]; });
      return;
    case FieldRole::kLabel:  // the bits of the int32, as PCL's uint32 label
      store_column<std::uint32_t>(buffer, layout, field, n,
                                  [&](std::size_t i) { return static_cast<std::uint32_t>(cloud.label[i]); });
      return;
    case FieldRole::kPadding:
    case FieldRole::kExtra: break;
  }
  store_extra(layout, field, n, buffer);
}

// PCL packs colours as uint32 0xAARRGGBB: little-endian bytes b g r a.
void add_colour_channels(OutLayout& layout, const ExtraField& extra, std::set<std::string>& taken) {
  const bool alpha = extra.name == "rgba";
  const std::pair<const char*, int> channels[] = {{"red", 2}, {"green", 1}, {"blue", 0}, {"alpha", 3}};
  for (const auto& [name, byte] : channels) {
    if (byte == 3 && !alpha) break;
    if (!taken.insert(name).second) {
      throw InvalidArgument("extra field '" + extra.name + "' is written as " + name +
                            ", which clashes with another field");
    }
    add_field(layout, name, ScalarType::kU8, FieldRole::kExtra, &extra, 1, byte);
  }
}

}  // namespace

bool is_packed_colour(const ExtraField& field) noexcept {
  return (field.name == "rgb" || field.name == "rgba") && field.size == 4 && field.count == 1 &&
         (field.type == 'U' || field.type == 'F' || field.type == 'I');
}

OutLayout make_layout(const PointCloud& cloud, bool colour_channels) {
  cloud.check_consistent();
  OutLayout layout;
  layout.world_xyz = !cloud.origin.isZero(0.0);
  if (!cloud.origin.allFinite()) throw InvalidArgument("point cloud origin is not finite");
  const ScalarType xyz = layout.world_xyz ? ScalarType::kF64 : ScalarType::kF32;
  add_field(layout, "x", xyz, FieldRole::kX);
  add_field(layout, "y", xyz, FieldRole::kY);
  add_field(layout, "z", xyz, FieldRole::kZ);
  if (cloud.has_intensity()) add_field(layout, "intensity", ScalarType::kF32, FieldRole::kIntensity);
  if (cloud.has_ring()) add_field(layout, "ring", ScalarType::kU16, FieldRole::kRing);
  if (cloud.has_time()) add_field(layout, "time", ScalarType::kF32, FieldRole::kTime);
  if (cloud.has_label()) add_field(layout, "label", ScalarType::kU32, FieldRole::kLabel);
  std::set<std::string> taken;
  for (const auto& f : layout.fields) taken.insert(f.name);
  for (const auto& extra : cloud.extra_fields) {
    ScalarType type = ScalarType::kF32;
    check_extra_field(extra, taken, type);
    taken.insert(extra.name);
    if (colour_channels && is_packed_colour(extra)) {
      add_colour_channels(layout, extra, taken);
    } else {
      add_field(layout, extra.name, type, FieldRole::kExtra, &extra, extra.count);
    }
  }
  return layout;
}

Bytes encode_points(const PointCloud& cloud, const OutLayout& layout) {
  Bytes buffer(cloud.size() * layout.point_step);
  if (cloud.empty()) return buffer;  // nothing to store (and the empty buffer's data() may be null)
  for (const auto& field : layout.fields) store_field(cloud, layout, field, buffer);
  return buffer;
}

Eigen::Isometry3d world_sensor_pose(const PointCloud& cloud) {
  Eigen::Isometry3d pose = cloud.sensor_pose;
  pose.translation() += cloud.origin;
  return pose;
}

}  // namespace planemap::io_detail
