// SemanticKITTI labels and the ground score used by the issue 4 accuracy tests and benchmark.
#include "planemap/semantic_kitti.hpp"

#include <cstring>
#include <fstream>
#include <string>

#include "planemap/error.hpp"

namespace planemap {

std::vector<std::uint32_t> read_semantic_kitti_labels(const std::filesystem::path& file, std::size_t expected_points) {
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(file, "cannot open the SemanticKITTI label file");
  const auto bytes = static_cast<std::size_t>(in.tellg());
  if (bytes % 4 != 0) {
    throw InputError(file, "size " + std::to_string(bytes) + " bytes is not a multiple of 4 (uint32 per point)");
  }
  if (bytes / 4 != expected_points) {
    throw InputError(file, "holds " + std::to_string(bytes / 4) + " labels but the cloud has " +
                               std::to_string(expected_points) + " points");
  }
  std::vector<std::uint32_t> labels(bytes / 4);
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(labels.data()), static_cast<std::streamsize>(bytes))) {
    throw InputError(file, "read failed after " + std::to_string(in.gcount()) + " bytes");
  }
  return labels;  // little-endian host (as every other planemap binary reader assumes)
}

bool is_ground_class(std::uint16_t c) noexcept { return c == 40 || c == 44 || c == 48 || c == 49 || c == 60 || c == 72; }

bool is_excluded_from_ground_score(std::uint16_t c) noexcept { return c == 0 || c == 1 || c == 70; }

double GroundScore::precision() const noexcept {
  const std::size_t d = true_positives + false_positives;
  return d == 0 ? 0.0 : static_cast<double>(true_positives) / static_cast<double>(d);
}
double GroundScore::recall() const noexcept {
  const std::size_t d = true_positives + false_negatives;
  return d == 0 ? 0.0 : static_cast<double>(true_positives) / static_cast<double>(d);
}
double GroundScore::f1() const noexcept {
  const double p = precision(), r = recall();
  return p + r == 0.0 ? 0.0 : 2.0 * p * r / (p + r);
}

GroundScore score_ground(const std::vector<std::uint8_t>& is_ground, const std::vector<std::uint32_t>& labels) {
  if (is_ground.size() != labels.size()) {
    throw InvalidArgument("score_ground: " + std::to_string(is_ground.size()) + " flags but " +
                          std::to_string(labels.size()) + " labels");
  }
  GroundScore s;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const std::uint16_t c = semantic_class(labels[i]);
    if (is_excluded_from_ground_score(c)) { ++s.excluded; continue; }
    const bool truth = is_ground_class(c), said = is_ground[i] != 0U;
    if (truth && said) ++s.true_positives;
    else if (said) ++s.false_positives;
    else if (truth) ++s.false_negatives;
    else ++s.true_negatives;
  }
  return s;
}

}  // namespace planemap
