#pragma once
// The point cloud reader targets: bytes -> io_detail::read_X_bytes (the reader read_cloud() uses, on
// the file's contents already in memory), then a consistency check of what it returned.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_common.hpp"
#include "io/io_detail.hpp"
#include "planemap/point_cloud.hpp"

namespace planemap::fuzz {

using Reader = PointCloud (*)(const std::filesystem::path&, const io_detail::Bytes&, const ReadOptions&);

inline void read_cloud_bytes(Reader reader, const char* name, const std::uint8_t* data, std::size_t size) {
  const io_detail::Bytes bytes(data, data + size);
  run_one([&] {
    const PointCloud cloud = reader(name, bytes, ReadOptions{});
    // A cloud a reader returns must be consistent (attribute sizes, width x height); check_consistent
    // throws InvalidArgument, which is a planemap::Error, so test it here rather than let it pass.
    try {
      cloud.check_consistent();
    } catch (const planemap::Error& e) {
      std::fprintf(stderr, "fuzz: reader returned an inconsistent cloud: %s\n", e.what());
      std::abort();
    }
    // Inf coordinates are always refused (io.hpp).
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      require(!cloud.points[i].array().isInf().any(), "a reader returned an Inf coordinate");
    }
  });
}

/// The encoding a PCD input's DATA line names, for splitting the PCD inputs between the three
/// targets: "binary_compressed", "binary", or anything else (ascii and malformed headers).
inline std::string_view pcd_data_kind(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::size_t at = text.find("DATA binary");
  if (at == std::string_view::npos) return "ascii";
  return text.substr(at).starts_with("DATA binary_compressed") ? "binary_compressed" : "binary";
}

}  // namespace planemap::fuzz
