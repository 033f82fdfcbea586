#pragma once
/// @file state_file.hpp
/// @brief The binary records of a run's saved state (odometry, city map), so that a long run killed
/// part-way can be resumed: fixed-size little-endian values, 3D vectors as three doubles, text
/// markers, and a reader that names the file and the field when something is missing or implausible.
/// @note The writers write the machine's own byte order; every supported target is little endian.

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <istream>
#include <ostream>
#include <string>
#include <string_view>
#include <type_traits>

#include <Eigen/Core>

#include "planemap/error.hpp"

namespace planemap {

/// Appends records to a state stream (usually the one write_file_atomically() hands out).
class StateWriter {
 public:
  explicit StateWriter(std::ostream& out) : out_(out) {}

  template <typename T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T> && std::is_arithmetic_v<T>, "plain numbers only");
    out_.write(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void put_vector(const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) put(v(i));
  }
  /// Writes @p text as it is (no length, no terminator): magic lines and end markers.
  void put_text(std::string_view text) { out_.write(text.data(), static_cast<std::streamsize>(text.size())); }

 private:
  std::ostream& out_;
};

/// Reads the records of a StateWriter back.
/// @throws InputError naming the file and the field for a truncated stream, a non-finite vector, an
///         implausible count or a missing marker.
class StateReader {
 public:
  /// @p kind names the state in messages ("odometry state", "city map state").
  StateReader(std::istream& in, std::filesystem::path file, std::string kind)
      : in_(in), file_(std::move(file)), kind_(std::move(kind)) {}

  template <typename T>
  [[nodiscard]] T get(const char* what) {
    static_assert(std::is_trivially_copyable_v<T> && std::is_arithmetic_v<T>, "plain numbers only");
    T value{};
    if (!in_.read(reinterpret_cast<char*>(&value), sizeof(T))) throw InputError(file_, std::string("truncated in ") + what);
    return value;
  }
  /// A finite double.
  [[nodiscard]] double get_finite(const char* what) {
    const double value = get<double>(what);
    if (!std::isfinite(value)) throw InputError(file_, std::string("non-finite value in ") + what);
    return value;
  }
  [[nodiscard]] Eigen::Vector3d get_vector(const char* what) {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v(i) = get<double>(what);
    if (!v.allFinite()) throw InputError(file_, std::string("non-finite value in ") + what);
    return v;
  }
  /// A u64 count of at most @p limit.
  [[nodiscard]] std::uint64_t get_count(const char* what, std::uint64_t limit) {
    const auto n = get<std::uint64_t>(what);
    if (n > limit) throw InputError(file_, std::string("implausible count in ") + what + ": " + std::to_string(n));
    return n;
  }
  /// Reads exactly @p text (a magic line or an end marker).
  void expect(std::string_view text, const char* what) {
    std::string got(text.size(), '\0');
    if (!in_.read(got.data(), static_cast<std::streamsize>(got.size())) || got != text) {
      throw InputError(file_, "not a planemap " + kind_ + " (" + what + " missing)");
    }
  }
  [[nodiscard]] const std::filesystem::path& file() const noexcept { return file_; }

 private:
  std::istream& in_;
  std::filesystem::path file_;
  std::string kind_;
};

}  // namespace planemap
