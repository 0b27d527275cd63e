#include "pose_graph/place_recognition/binary_vocabulary.h"

#include "place_test_data.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

namespace pose_graph {
namespace {

// BRIEF descriptions of every EuRoC image, computed once for all tests of this file.
const std::vector<std::vector<BriefDescriptor>>& eurocDescriptions() {
  static const std::vector<std::vector<BriefDescriptor>> descriptions = [] {
    std::vector<std::vector<BriefDescriptor>> all;
    const BriefExtractor brief;
    for (const cv::Mat& image : testing::loadEurocImages()) {
      all.push_back(testing::describeFast(brief, image));
    }
    return all;
  }();
  return descriptions;
}

// Trained on every third image; the others are unseen queries.
const BinaryVocabulary& smallVocabulary() {
  static const BinaryVocabulary vocabulary = [] {
    std::vector<std::vector<BriefDescriptor>> training;
    for (size_t i = 0; i < eurocDescriptions().size(); i += 3) training.push_back(eurocDescriptions()[i]);
    VocabularyTrainingParams params;
    params.branching = 8;
    params.depth = 3;
    return BinaryVocabulary::train(training, params);
  }();
  return vocabulary;
}

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("pose_graph_test_vocabulary_" + std::to_string(::getpid()) + "_" + name)).string();
}

#define SKIP_WITHOUT_EUROC()                                                       \
  if (eurocDescriptions().empty())                                                 \
  GTEST_SKIP() << "no EuRoC images in " << testing::eurocImageDir()

TEST(BinaryVocabulary, L1ScoreIsOneMinusHalfTheL1DistanceOfNormalizedVectors) {
  const BowVector a = {{1, 0.5}, {4, 0.25}, {9, 0.25}};
  const BowVector b = {{0, 0.2}, {4, 0.4}, {9, 0.1}, {12, 0.3}};
  std::map<int, double> difference;
  for (const auto& e : a) difference[e.word] += e.weight;
  for (const auto& e : b) difference[e.word] -= e.weight;
  double l1 = 0.0;
  for (const auto& [word, d] : difference) l1 += std::abs(d);
  EXPECT_NEAR(l1Score(a, b), 1.0 - 0.5 * l1, 1e-12);
  EXPECT_NEAR(l1Score(a, a), 1.0, 1e-12);
  EXPECT_NEAR(l1Score(a, {{2, 1.0}}), 0.0, 1e-12);
}

TEST(BinaryVocabulary, TrainingIsDeterministicAndGivesAFullTree) {
  SKIP_WITHOUT_EUROC();
  const BinaryVocabulary& vocabulary = smallVocabulary();
  EXPECT_EQ(vocabulary.branching(), 8);
  EXPECT_EQ(vocabulary.depth(), 3);
  EXPECT_GT(vocabulary.wordCount(), 400);  // 8^3 = 512 at most
  EXPECT_LE(vocabulary.wordCount(), 512);
  std::vector<std::vector<BriefDescriptor>> training;
  for (size_t i = 0; i < eurocDescriptions().size(); i += 3) training.push_back(eurocDescriptions()[i]);
  VocabularyTrainingParams params;
  params.branching = 8;
  params.depth = 3;
  EXPECT_TRUE(BinaryVocabulary::train(training, params) == vocabulary);
  params.seed = 99;
  EXPECT_FALSE(BinaryVocabulary::train(training, params) == vocabulary);
  // Words seen in every training image carry no information.
  int zero_idf = 0;
  for (int w = 0; w < vocabulary.wordCount(); ++w) zero_idf += vocabulary.idf(w) == 0.0;
  EXPECT_LT(zero_idf, vocabulary.wordCount() / 4);
}

TEST(BinaryVocabulary, TransformIsNormalizedAndIdenticalImagesScoreOne) {
  SKIP_WITHOUT_EUROC();
  const BowVector bow = smallVocabulary().transform(eurocDescriptions()[10]);
  double sum = 0.0;
  for (size_t i = 0; i < bow.size(); ++i) {
    sum += bow[i].weight;
    EXPECT_GT(bow[i].weight, 0.0);
    if (i > 0) {
      EXPECT_LT(bow[i - 1].word, bow[i].word);
    }
  }
  EXPECT_NEAR(sum, 1.0, 1e-9);
  EXPECT_NEAR(l1Score(bow, smallVocabulary().transform(eurocDescriptions()[10])), 1.0, 1e-12);
  EXPECT_TRUE(smallVocabulary().transform({}).empty());
}

// The 95 frames are the nearly static start of V1_01 (the MAV vibrates on the ground), so every
// pair looks alike; still the most similar frame of an unseen one lies within 0.5 s of it, and the
// next frame scores clearly higher than the frame 2.4 s away.
TEST(BinaryVocabulary, UnseenImagesRankTheirTimeNeighboursFirst) {
  SKIP_WITHOUT_EUROC();
  const auto& descriptions = eurocDescriptions();
  std::vector<BowVector> bows;
  for (const auto& d : descriptions) bows.push_back(smallVocabulary().transform(d));
  const int n = static_cast<int>(bows.size());
  int neighbour_first = 0, queries = 0;
  double near_score = 0.0, far_score = 0.0;
  for (int i = 1; i < n; i += 3) {  // not in the training set
    int best = -1;
    double best_score = -1.0;
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const double s = l1Score(bows[i], bows[j]);
      if (s > best_score) best_score = s, best = j;
    }
    neighbour_first += std::abs(best - i) <= 10;
    ++queries;
    if (i + 1 < n) near_score += l1Score(bows[i], bows[i + 1]);
    far_score += l1Score(bows[i], bows[(i + n / 2) % n]);
  }
  EXPECT_GE(neighbour_first, 0.7 * queries) << neighbour_first << " of " << queries;
  EXPECT_GT(near_score / queries, 1.2 * far_score / queries);
}

TEST(BinaryVocabulary, SaveLoadRoundTripIsIdentical) {
  SKIP_WITHOUT_EUROC();
  const std::string path = tempPath("round_trip.bin");
  smallVocabulary().save(path);
  const BinaryVocabulary loaded = BinaryVocabulary::load(path);
  EXPECT_TRUE(loaded == smallVocabulary());
  for (size_t i = 0; i < eurocDescriptions().size(); i += 17) {
    const BowVector a = loaded.transform(eurocDescriptions()[i]);
    const BowVector b = smallVocabulary().transform(eurocDescriptions()[i]);
    ASSERT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].word, b[k].word);
      EXPECT_EQ(a[k].weight, b[k].weight);
    }
  }
  std::remove(path.c_str());
}

void expectLoadErrorNaming(const std::string& path, const std::string& what) {
  try {
    BinaryVocabulary::load(path);
    ADD_FAILURE() << "loading " << path << " did not throw";
  } catch (const VocabularyError& error) {
    EXPECT_NE(std::string(error.what()).find(path), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find(what), std::string::npos) << error.what();
  }
}

TEST(BinaryVocabulary, MissingOrCorruptFilesAreClearErrors) {
  SKIP_WITHOUT_EUROC();
  expectLoadErrorNaming(tempPath("does_not_exist.bin"), "cannot open");

  const std::string path = tempPath("corrupt.bin");
  smallVocabulary().save(path);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  auto write = [&](const std::string& content) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(content.data(), content.size());
  };
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x10;
  write(flipped);
  expectLoadErrorNaming(path, "checksum");
  write(bytes.substr(0, bytes.size() / 3));
  expectLoadErrorNaming(path, "checksum");
  write("not a vocabulary at all");
  expectLoadErrorNaming(path, "magic");
  std::string future = bytes;
  future[8] = 7;  // format version
  write(future);
  expectLoadErrorNaming(path, "version");
  std::remove(path.c_str());
}

TEST(BinaryVocabulary, CommittedVocabularyLoadsAndScoresIdenticalImagesOne) {
  const std::string path = std::string(VINS_REPO_DIR) + "/support_files/brief_k10L4.bin";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  const BinaryVocabulary vocabulary = BinaryVocabulary::load(path);
  EXPECT_EQ(vocabulary.branching(), 10);
  EXPECT_EQ(vocabulary.depth(), 4);
  EXPECT_GT(vocabulary.wordCount(), 5000);
  SKIP_WITHOUT_EUROC();
  const BowVector a = vocabulary.transform(eurocDescriptions()[40]);
  EXPECT_NEAR(l1Score(a, vocabulary.transform(eurocDescriptions()[40])), 1.0, 1e-12);
  EXPECT_GT(l1Score(a, vocabulary.transform(eurocDescriptions()[41])),
            l1Score(a, vocabulary.transform(testing::describeFast(
                           BriefExtractor(), testing::loadUnrelatedImages().front()))));
}

}  // namespace
}  // namespace pose_graph
