#pragma once
/// @file semantic_kitti.hpp
/// @brief SemanticKITTI per-point labels (.label files) and ground accuracy measured against them.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace planemap {

/// Reads a SemanticKITTI .label file: one little-endian uint32 per point, the low 16 bits the
/// semantic class, the high 16 bits the instance.
/// @throws InputError naming the file when it cannot be read, its size is not a multiple of 4, or
///         it does not hold exactly @p expected_points labels (pass the cloud's size()).
[[nodiscard]] std::vector<std::uint32_t> read_semantic_kitti_labels(const std::filesystem::path& file,
                                                                    std::size_t expected_points);

/// Semantic class of a raw label (its low 16 bits).
[[nodiscard]] constexpr std::uint16_t semantic_class(std::uint32_t label) noexcept {
  return static_cast<std::uint16_t>(label & 0xFFFFU);
}

/// Ground classes: 40 road, 44 parking, 48 sidewalk, 49 other-ground, 60 lane-marking, 72 terrain.
[[nodiscard]] bool is_ground_class(std::uint16_t semantic) noexcept;

/// Classes left out of ground precision and recall: 0 unlabeled, 1 outlier, 70 vegetation (its
/// boundary with terrain is not well defined).
[[nodiscard]] bool is_excluded_from_ground_score(std::uint16_t semantic) noexcept;

/// Precision, recall and F1 of a ground segmentation against SemanticKITTI labels.
struct GroundScore {
  std::size_t true_positives = 0, false_positives = 0, false_negatives = 0, true_negatives = 0;
  std::size_t excluded = 0;  ///< Points of excluded classes (and NaN points).
  [[nodiscard]] double precision() const noexcept;
  [[nodiscard]] double recall() const noexcept;
  [[nodiscard]] double f1() const noexcept;
};

/// Scores per-point ground flags (1 ground) against raw labels; both must have the same size.
/// @throws InvalidArgument when the sizes differ.
[[nodiscard]] GroundScore score_ground(const std::vector<std::uint8_t>& is_ground, const std::vector<std::uint32_t>& labels);

}  // namespace planemap
