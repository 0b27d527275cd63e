#include "pose_graph/place_recognition/bow_database.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pose_graph {

BowDatabase::BowDatabase(int word_count) : postings_(std::max(word_count, 0)) {
  if (word_count <= 0) throw std::invalid_argument("BowDatabase needs a vocabulary with words");
}

int BowDatabase::add(const BowVector& bow) {
  const int entry = entry_count_++;
  for (const BowEntry& e : bow) {
    if (e.word < 0 || e.word >= wordCount()) {
      throw std::out_of_range("BowDatabase::add: word " + std::to_string(e.word) +
                              " outside the vocabulary");
    }
    postings_[e.word].push_back({entry, e.weight});
  }
  return entry;
}

std::vector<DatabaseMatch> BowDatabase::query(const BowVector& bow, int max_results,
                                              int max_entry) const {
  std::vector<DatabaseMatch> matches;
  max_entry = std::min(max_entry, entry_count_);
  if (max_results <= 0 || max_entry <= 0) return matches;

  // Only shared words contribute to the L1 score: 0.5 * sum(|a| + |b| - |a - b|).
  std::vector<double> sums(max_entry, 0.0);
  std::vector<char> touched(max_entry, 0);
  for (const BowEntry& q : bow) {
    if (q.word < 0 || q.word >= wordCount()) continue;
    for (const Posting& p : postings_[q.word]) {
      if (p.entry >= max_entry) break;  // postings are sorted by entry
      sums[p.entry] += std::abs(q.weight) + std::abs(p.weight) - std::abs(q.weight - p.weight);
      touched[p.entry] = 1;
    }
  }
  for (int entry = 0; entry < max_entry; ++entry) {
    if (touched[entry]) matches.push_back({entry, 0.5 * sums[entry]});
  }
  const size_t keep = std::min<size_t>(max_results, matches.size());
  std::partial_sort(matches.begin(), matches.begin() + keep, matches.end(),
                    [](const DatabaseMatch& a, const DatabaseMatch& b) {
                      return a.score > b.score || (a.score == b.score && a.entry < b.entry);
                    });
  matches.resize(keep);
  return matches;
}

}  // namespace pose_graph
