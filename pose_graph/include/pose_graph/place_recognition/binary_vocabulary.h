// A vocabulary tree of binary (BRIEF) words: hierarchical k-medians (bit-wise majority centres,
// k-means++ seeding), branching k, depth L, TF-IDF weights with the IDF learned in training.
// Images become L1-normalized bag-of-words vectors compared by the L1 score
//   s(v1, v2) = 1 - 0.5 * |v1 - v2|_1      (1: same distribution of words, 0: no word shared).
#pragma once

#include "pose_graph/place_recognition/brief_descriptor.h"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace pose_graph {

class VocabularyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BowEntry {
  int word = -1;
  double weight = 0.0;
};
// Sparse, sorted by word, L1 norm 1 (or empty).
using BowVector = std::vector<BowEntry>;

// s = 0.5 * sum over shared words of (|a| + |b| - |a - b|), equal to 1 - 0.5 |v1 - v2|_1 for
// L1-normalized vectors.
double l1Score(const BowVector& a, const BowVector& b);

struct VocabularyTrainingParams {
  int branching = 10;         // k: children per node
  int depth = 4;              // L: levels below the root (up to k^L words)
  int max_iterations = 25;    // k-medians rounds per node (stops earlier when stable)
  std::uint32_t seed = 1;     // k-means++ seeding
};

class BinaryVocabulary {
 public:
  BinaryVocabulary() = default;

  // Builds the tree from the descriptors of each training image and learns IDF = log(N / n_w)
  // (N images, n_w of them containing word w). Throws std::invalid_argument on bad params or
  // no descriptors.
  static BinaryVocabulary train(const std::vector<std::vector<BriefDescriptor>>& images,
                                const VocabularyTrainingParams& params);

  // Binary file: magic "PGBRIEFV", format version, k, L, nodes, checksum. Errors name the file.
  void save(const std::string& path) const;
  static BinaryVocabulary load(const std::string& path);

  // The leaf (word id in [0, wordCount())) reached by descending to the nearest centre per level.
  int wordOf(const BriefDescriptor& descriptor) const;
  // TF-IDF bag of words of one image's descriptors, L1-normalized; words of zero weight dropped.
  BowVector transform(const std::vector<BriefDescriptor>& descriptors) const;

  bool empty() const { return words_.empty(); }
  int wordCount() const { return static_cast<int>(words_.size()); }
  int branching() const { return branching_; }
  int depth() const { return depth_; }
  double idf(int word) const { return idf_.at(word); }

  bool operator==(const BinaryVocabulary& other) const;

 private:
  struct Node {
    BriefDescriptor centre;
    int first_child = -1;  // children are nodes [first_child, first_child + child_count)
    int child_count = 0;
    int word = -1;         // >= 0 for leaves
    bool operator==(const Node& o) const {
      return centre == o.centre && first_child == o.first_child && child_count == o.child_count &&
             word == o.word;
    }
  };
  friend class VocabularyBuilder;

  void validate(const std::string& source) const;  // throws VocabularyError

  int branching_ = 0;
  int depth_ = 0;
  std::vector<Node> nodes_;  // nodes_[0] is the root (no centre)
  std::vector<int> words_;   // word id -> node index
  std::vector<double> idf_;  // word id -> IDF weight
};

}  // namespace pose_graph
