// libFuzzer target: PCD with DATA binary (inputs whose DATA line names another encoding are left to
// the other PCD targets, so that each keeps its own corpus).
#include "fuzz_cloud.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (planemap::fuzz::pcd_data_kind(data, size) != "binary") return -1;  // -1: not added to the corpus
  planemap::fuzz::read_cloud_bytes(&planemap::io_detail::read_pcd_bytes, "fuzz.pcd", data, size);
  return 0;
}
