// libFuzzer target: the PLY reader on arbitrary bytes.
#include "fuzz_cloud.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  planemap::fuzz::read_cloud_bytes(&planemap::io_detail::read_ply_bytes, "fuzz.ply", data, size);
  return 0;
}
