#include "pose_graph/place_recognition/bow_database.h"

#include "place_test_data.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cstdio>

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

// Scores worked out by hand from s(v, w) = 1 - 0.5 |v - w|_1 (L1-normalized vectors), for the
// query q = (0.3, 0.6, 0.1, 0) over words 0..3:
//   A = (0.5, 0.5, 0, 0):  |q - A|_1 = 0.2 + 0.1 + 0.1       = 0.4  ->  0.8
//   B = (0, 0.5, 0.5, 0):  |q - B|_1 = 0.3 + 0.1 + 0.4       = 0.8  ->  0.6
//   C = (0, 0, 0, 1):      no shared word                           ->  0 (not returned)
//   D = q                                                           ->  1
TEST(BowDatabase, HandMadeVectorsGetTheirHandComputedScores) {
  const BowVector a = {{0, 0.5}, {1, 0.5}};
  const BowVector b = {{1, 0.5}, {2, 0.5}};
  const BowVector c = {{3, 1.0}};
  const BowVector q = {{0, 0.3}, {1, 0.6}, {2, 0.1}};
  BowDatabase database(4);
  for (const BowVector& v : {a, b, c, q}) database.add(v);

  const auto all = database.query(q, 10, database.size());
  ASSERT_EQ(all.size(), 3u);  // C shares no word
  std::printf("  figure: scores of D, A, B = %.6f, %.6f, %.6f (by hand 1, 0.8, 0.6)\n",
              all[0].score, all[1].score, all[2].score);
  EXPECT_EQ(all[0].entry, 3);
  EXPECT_NEAR(all[0].score, 1.0, 1e-12);
  EXPECT_EQ(all[1].entry, 0);
  EXPECT_NEAR(all[1].score, 0.8, 1e-12);
  EXPECT_EQ(all[2].entry, 1);
  EXPECT_NEAR(all[2].score, 0.6, 1e-12);
  EXPECT_NEAR(l1Score(q, a), 0.8, 1e-12);
  EXPECT_NEAR(l1Score(q, b), 0.6, 1e-12);
  EXPECT_NEAR(l1Score(q, c), 0.0, 1e-12);

  const auto older = database.query(q, 10, 2);  // entries 0 and 1 only
  ASSERT_EQ(older.size(), 2u);
  EXPECT_EQ(older[0].entry, 0);
  EXPECT_EQ(older[1].entry, 1);
  const auto best = database.query(q, 1, database.size());
  ASSERT_EQ(best.size(), 1u);
  EXPECT_EQ(best[0].entry, 3);
}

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
