#pragma once
// Packing of integer voxel coordinates into one 64-bit hash key (21 bits per axis), shared by the
// voxel map, the downsampling and the odometry's global map.
#include <cstdint>

#include <Eigen/Core>

namespace planemap::odometry_internal {

inline constexpr int kKeyBits = 21;
inline constexpr std::int64_t kKeyOffset = std::int64_t{1} << (kKeyBits - 1);
inline constexpr std::uint64_t kKeyMask = (std::uint64_t{1} << kKeyBits) - 1U;

[[nodiscard]] inline std::uint64_t encode_key(int x, int y, int z) noexcept {
  const auto field = [](int v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(v) + kKeyOffset) & kKeyMask; };
  return field(x) | (field(y) << kKeyBits) | (field(z) << (2 * kKeyBits));
}

[[nodiscard]] inline Eigen::Vector3i decode_key(std::uint64_t code) noexcept {
  const auto field = [code](int shift) { return static_cast<int>(static_cast<std::int64_t>((code >> shift) & kKeyMask) - kKeyOffset); };
  return {field(0), field(kKeyBits), field(2 * kKeyBits)};
}

/// The cell of @p point at @p inverse_cell (1 / cell size); false when it is not finite or beyond
/// the key range.
[[nodiscard]] inline bool cell_code(const Eigen::Vector3d& point, double inverse_cell, std::uint64_t& code) noexcept {
  const Eigen::Array3d scaled = (point * inverse_cell).array().floor();
  if (!scaled.allFinite() || (scaled.abs() >= static_cast<double>(kKeyOffset - 1)).any()) return false;
  code = encode_key(static_cast<int>(scaled.x()), static_cast<int>(scaled.y()), static_cast<int>(scaled.z()));
  return true;
}

}  // namespace planemap::odometry_internal
