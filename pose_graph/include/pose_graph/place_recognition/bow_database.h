// Inverted-index image database: word -> (entry, weight) postings, answering "the N entries most
// similar (L1 score) to this bag-of-words vector among entries [0, max_entry)".
#pragma once

#include "pose_graph/place_recognition/binary_vocabulary.h"

#include <vector>

namespace pose_graph {

struct DatabaseMatch {
  int entry = -1;      // position of the entry in insertion order
  double score = 0.0;  // L1 score in [0, 1]
};

class BowDatabase {
 public:
  explicit BowDatabase(int word_count);

  // Adds one image's BoW vector; returns its entry (0, 1, 2, ... in insertion order).
  int add(const BowVector& bow);

  // The `max_results` best entries with index < max_entry (pass size() for all), best first;
  // entries sharing no word with `bow` are never returned.
  std::vector<DatabaseMatch> query(const BowVector& bow, int max_results, int max_entry) const;

  int size() const { return entry_count_; }
  int wordCount() const { return static_cast<int>(postings_.size()); }

 private:
  struct Posting {
    int entry;
    double weight;
  };
  std::vector<std::vector<Posting>> postings_;  // per word, entries in increasing order
  int entry_count_ = 0;
};

}  // namespace pose_graph
