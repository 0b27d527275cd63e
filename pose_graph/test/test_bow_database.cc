#include "pose_graph/place_recognition/bow_database.h"

#include "place_test_data.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace pose_graph {
namespace {

struct DatabaseFixture : ::testing::Test {
  void SetUp() override {
    images = testing::loadEurocImages(6);  // 16 images 0.3 s apart
    const auto unrelated = testing::loadUnrelatedImages();
    images.insert(images.end(), unrelated.begin(), unrelated.end());
    if (images.size() < 20) GTEST_SKIP() << "no EuRoC / skimage images";
    std::vector<std::vector<BriefDescriptor>> descriptions;
    for (const cv::Mat& image : images) descriptions.push_back(testing::describeFast(brief, image));
    VocabularyTrainingParams params;
    params.branching = 6;
    params.depth = 4;
    vocabulary = BinaryVocabulary::train(descriptions, params);
    for (const auto& d : descriptions) bows.push_back(vocabulary.transform(d));
  }
  BriefExtractor brief;
  std::vector<cv::Mat> images;
  BinaryVocabulary vocabulary;
  std::vector<BowVector> bows;
};

TEST_F(DatabaseFixture, TopMatchOfAStoredImageIsItselfWithTheL1Score) {
  BowDatabase database(vocabulary.wordCount());
  for (size_t i = 0; i < bows.size(); ++i) EXPECT_EQ(database.add(bows[i]), static_cast<int>(i));
  EXPECT_EQ(database.size(), static_cast<int>(bows.size()));
  for (size_t i = 0; i < bows.size(); ++i) {
    const auto matches = database.query(bows[i], 4, database.size());
    ASSERT_EQ(matches.size(), 4u);
    EXPECT_EQ(matches[0].entry, static_cast<int>(i));
    EXPECT_NEAR(matches[0].score, 1.0, 1e-9);
    for (size_t k = 0; k < matches.size(); ++k) {
      EXPECT_NEAR(matches[k].score, l1Score(bows[i], bows[matches[k].entry]), 1e-9);
      if (k > 0) {
        EXPECT_LE(matches[k].score, matches[k - 1].score);
      }
    }
  }
}

TEST_F(DatabaseFixture, ShiftedImageFindsItsOriginalAndMaxEntryExcludesNewerOnes) {
  BowDatabase database(vocabulary.wordCount());
  for (const BowVector& bow : bows) database.add(bow);
  const int target = static_cast<int>(images.size()) - 5;  // an unrelated image
  cv::Mat shifted;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, -4, 0, 1, 3);
  cv::warpAffine(images[target], shifted, shift, images[target].size(), cv::INTER_LINEAR,
                 cv::BORDER_REFLECT);
  const BowVector query = vocabulary.transform(testing::describeFast(brief, shifted));
  const auto matches = database.query(query, 3, database.size());
  ASSERT_FALSE(matches.empty());
  EXPECT_EQ(matches[0].entry, target);
  EXPECT_GT(matches[0].score, 2.0 * matches[1].score);

  const auto older = database.query(query, 50, target);
  for (const DatabaseMatch& m : older) EXPECT_LT(m.entry, target);
  EXPECT_TRUE(database.query(query, 5, 0).empty());
  EXPECT_TRUE(database.query(query, 0, database.size()).empty());
  EXPECT_THROW(database.add({{vocabulary.wordCount(), 1.0}}), std::out_of_range);
}

TEST_F(DatabaseFixture, EurocQueryPrefersEurocImagesOverUnrelatedOnes) {
  BowDatabase database(vocabulary.wordCount());
  for (const BowVector& bow : bows) database.add(bow);
  const int euroc_count = static_cast<int>(testing::loadEurocImages(6).size());
  // An EuRoC image that is not in the database (between two stored ones).
  const cv::Mat unseen = testing::loadEurocImages(1)[3 * 6 + 3];
  const auto matches =
      database.query(vocabulary.transform(testing::describeFast(brief, unseen)), 3, database.size());
  ASSERT_EQ(matches.size(), 3u);
  for (const DatabaseMatch& m : matches) EXPECT_LT(m.entry, euroc_count);
  EXPECT_GT(matches[0].score, 0.3);
}

}  // namespace
}  // namespace pose_graph
