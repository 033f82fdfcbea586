// libFuzzer target: the KITTI reader on arbitrary bytes.
#include "fuzz_cloud.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  planemap::fuzz::read_cloud_bytes(&planemap::io_detail::read_kitti_bytes, "fuzz.bin", data, size);
  return 0;
}
