#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "planemap/error.hpp"
#include "planemap/semantic_kitti.hpp"
#include "test_data.hpp"

namespace planemap {
namespace {

void write_bytes(const std::filesystem::path& file, const std::vector<std::uint32_t>& v, std::size_t extra = 0) {
  std::ofstream out(file, std::ios::binary);
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * 4));
  for (std::size_t i = 0; i < extra; ++i) out.put('\0');
}

TEST(SemanticKitti, ReadsLabelsAndRefusesWrongSizesNamingTheFile) {
  test::ScratchDir dir;
  const auto file = dir / "scan.label";
  write_bytes(file, {40U | (7U << 16), 10U, 70U});
  const auto labels = read_semantic_kitti_labels(file, 3);
  ASSERT_EQ(labels.size(), 3U);
  EXPECT_EQ(semantic_class(labels[0]), 40);
  EXPECT_EQ(labels[0] >> 16, 7U);
  try {
    (void)read_semantic_kitti_labels(file, 4);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_NE(std::string(e.what()).find("holds 3 labels but the cloud has 4 points"), std::string::npos) << e.what();
  }
  write_bytes(file, {1U}, 2);
  EXPECT_THROW((void)read_semantic_kitti_labels(file, 1), InputError);
  EXPECT_THROW((void)read_semantic_kitti_labels(dir / "missing.label", 1), InputError);
}

TEST(SemanticKitti, GroundClassesAndScore) {
  for (const std::uint16_t c : {40, 44, 48, 49, 60, 72}) EXPECT_TRUE(is_ground_class(c)) << c;
  for (const std::uint16_t c : {0, 1, 10, 50, 51, 70, 80}) EXPECT_FALSE(is_ground_class(c)) << c;
  for (const std::uint16_t c : {0, 1, 70}) EXPECT_TRUE(is_excluded_from_ground_score(c)) << c;
  // road said ground, sidewalk missed, car said ground, building right, vegetation excluded.
  const GroundScore s = score_ground({1, 0, 1, 0, 1}, {40, 48, 10, 50, 70});
  EXPECT_EQ(s.true_positives, 1U);
  EXPECT_EQ(s.false_negatives, 1U);
  EXPECT_EQ(s.false_positives, 1U);
  EXPECT_EQ(s.true_negatives, 1U);
  EXPECT_EQ(s.excluded, 1U);
  EXPECT_DOUBLE_EQ(s.precision(), 0.5);
  EXPECT_DOUBLE_EQ(s.recall(), 0.5);
  EXPECT_DOUBLE_EQ(s.f1(), 0.5);
  EXPECT_THROW((void)score_ground({1}, {40, 40}), InvalidArgument);
}

TEST(SemanticKitti, RealLabelsMatchTheirScans) {
  PLANEMAP_REQUIRE_SHARED_DATA("kitti/000000.label");
  const auto labels = read_semantic_kitti_labels(test::shared_data_dir() / "kitti/000000.label", 124668);
  std::size_t road = 0;
  for (const auto l : labels) road += semantic_class(l) == 40 ? 1U : 0U;
  EXPECT_EQ(road, 34228U);  // counted independently with numpy
  EXPECT_THROW((void)read_semantic_kitti_labels(test::shared_data_dir() / "kitti/000000.label", 124667), InputError);
}

}  // namespace
}  // namespace planemap
