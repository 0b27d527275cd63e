// Vocabulary training: hierarchical k-medians on binary descriptors, then IDF from the images.
#include "pose_graph/place_recognition/binary_vocabulary.h"

#include <cmath>
#include <deque>
#include <limits>
#include <random>

namespace pose_graph {
namespace {

// Uniform in [0, 1) from mt19937's raw output (std:: distributions differ between libraries).
double uniform01(std::mt19937& rng) { return static_cast<double>(rng()) / 4294967296.0; }

// Bit-wise majority of the members: the centre minimizing the summed Hamming distance.
BriefDescriptor majorityCentre(const std::vector<const BriefDescriptor*>& members) {
  std::array<int, BriefDescriptor::kBits> ones{};
  for (const BriefDescriptor* d : members) {
    for (int w = 0; w < 4; ++w) {
      for (std::uint64_t bits = d->words[w]; bits != 0; bits &= bits - 1) {
        ++ones[w * 64 + __builtin_ctzll(bits)];
      }
    }
  }
  BriefDescriptor centre;
  for (int bit = 0; bit < BriefDescriptor::kBits; ++bit) {
    if (2 * ones[bit] > static_cast<int>(members.size())) centre.setBit(bit);
  }
  return centre;
}

int nearestCentre(const BriefDescriptor& d, const std::vector<BriefDescriptor>& centres) {
  int best = 0;
  int best_distance = std::numeric_limits<int>::max();
  for (size_t c = 0; c < centres.size(); ++c) {
    const int distance = hammingDistance(d, centres[c]);
    if (distance < best_distance) {
      best_distance = distance;
      best = static_cast<int>(c);
    }
  }
  return best;
}

// k-means++ seeding: each next centre drawn with probability proportional to D^2.
std::vector<BriefDescriptor> seedCentres(const std::vector<const BriefDescriptor*>& data, int k,
                                         std::mt19937& rng) {
  std::vector<BriefDescriptor> centres{*data[rng() % data.size()]};
  std::vector<double> squared(data.size());
  for (size_t i = 0; i < data.size(); ++i) {
    const double d = hammingDistance(*data[i], centres[0]);
    squared[i] = d * d;
  }
  while (static_cast<int>(centres.size()) < k) {
    double total = 0.0;
    for (double s : squared) total += s;
    if (total <= 0.0) break;  // every descriptor already coincides with a centre
    const double target = uniform01(rng) * total;
    size_t chosen = 0;
    for (double cumulative = squared[0]; cumulative <= target && chosen + 1 < data.size();) {
      cumulative += squared[++chosen];
    }
    centres.push_back(*data[chosen]);
    for (size_t i = 0; i < data.size(); ++i) {
      const double d = hammingDistance(*data[i], centres.back());
      squared[i] = std::min(squared[i], d * d);
    }
  }
  return centres;
}

// Clusters `data` into at most k groups; the returned groups are non-empty and each member is
// nearest to its group's centre.
std::vector<std::pair<BriefDescriptor, std::vector<const BriefDescriptor*>>> kMedians(
    const std::vector<const BriefDescriptor*>& data, int k, int max_iterations, std::mt19937& rng) {
  std::vector<std::pair<BriefDescriptor, std::vector<const BriefDescriptor*>>> groups;
  if (static_cast<int>(data.size()) <= k) {  // one leaf per descriptor, as small nodes get
    for (const BriefDescriptor* d : data) groups.push_back({*d, {d}});
    return groups;
  }
  std::vector<BriefDescriptor> centres = seedCentres(data, k, rng);
  std::vector<int> assignment(data.size(), -1);
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    bool changed = false;
    for (size_t i = 0; i < data.size(); ++i) {
      const int nearest = nearestCentre(*data[i], centres);
      changed = changed || nearest != assignment[i];
      assignment[i] = nearest;
    }
    // Stop with the assignment matching the current centres (descent then finds the same leaf).
    if (!changed || iteration + 1 == max_iterations) break;
    std::vector<std::vector<const BriefDescriptor*>> members(centres.size());
    for (size_t i = 0; i < data.size(); ++i) members[assignment[i]].push_back(data[i]);
    for (size_t c = 0; c < centres.size(); ++c) {
      if (!members[c].empty()) centres[c] = majorityCentre(members[c]);
    }
  }
  std::vector<std::vector<const BriefDescriptor*>> members(centres.size());
  for (size_t i = 0; i < data.size(); ++i) members[assignment[i]].push_back(data[i]);
  for (size_t c = 0; c < centres.size(); ++c) {
    if (!members[c].empty()) groups.push_back({centres[c], std::move(members[c])});
  }
  return groups;
}

}  // namespace

// Grows the tree breadth-first so that siblings are contiguous in the node array.
class VocabularyBuilder {
 public:
  static BinaryVocabulary build(const std::vector<std::vector<BriefDescriptor>>& images,
                                const VocabularyTrainingParams& params) {
    if (params.branching < 2 || params.depth < 1 || params.max_iterations < 1) {
      throw std::invalid_argument("vocabulary training needs branching >= 2, depth >= 1, "
                                  "max_iterations >= 1");
    }
    std::vector<const BriefDescriptor*> all;
    for (const auto& image : images) {
      for (const BriefDescriptor& d : image) all.push_back(&d);
    }
    if (all.empty()) throw std::invalid_argument("vocabulary training without descriptors");

    BinaryVocabulary vocabulary;
    vocabulary.branching_ = params.branching;
    vocabulary.depth_ = params.depth;
    vocabulary.nodes_.emplace_back();  // root

    struct Pending {
      int node;
      int level;
      std::vector<const BriefDescriptor*> members;
    };
    std::deque<Pending> pending;
    pending.push_back({0, 0, std::move(all)});
    std::mt19937 rng(params.seed);
    while (!pending.empty()) {
      Pending current = std::move(pending.front());
      pending.pop_front();
      auto groups = kMedians(current.members, params.branching, params.max_iterations, rng);
      const int first_child = static_cast<int>(vocabulary.nodes_.size());
      vocabulary.nodes_[current.node].first_child = first_child;
      vocabulary.nodes_[current.node].child_count = static_cast<int>(groups.size());
      for (auto& group : groups) {
        const int child = static_cast<int>(vocabulary.nodes_.size());
        vocabulary.nodes_.emplace_back();
        vocabulary.nodes_.back().centre = group.first;
        if (current.level + 1 < params.depth && group.second.size() > 1) {
          pending.push_back({child, current.level + 1, std::move(group.second)});
        }
      }
    }
    for (size_t i = 0; i < vocabulary.nodes_.size(); ++i) {
      BinaryVocabulary::Node& node = vocabulary.nodes_[i];
      if (node.child_count == 0) {
        node.first_child = -1;
        node.word = static_cast<int>(vocabulary.words_.size());
        vocabulary.words_.push_back(static_cast<int>(i));
      }
    }
    learnIdf(images, vocabulary);
    vocabulary.validate("trained vocabulary");
    return vocabulary;
  }

 private:
  // IDF = log(N / n_w); a word no training image reaches gets log(N), the rarest possible.
  static void learnIdf(const std::vector<std::vector<BriefDescriptor>>& images,
                       BinaryVocabulary& vocabulary) {
    std::vector<int> images_with_word(vocabulary.words_.size(), 0);
    std::vector<int> last_image(vocabulary.words_.size(), -1);
    int image_count = 0;
    for (const auto& image : images) {
      if (image.empty()) continue;
      for (const BriefDescriptor& d : image) {
        const int word = vocabulary.wordOf(d);
        if (last_image[word] != image_count) {
          last_image[word] = image_count;
          ++images_with_word[word];
        }
      }
      ++image_count;
    }
    vocabulary.idf_.resize(vocabulary.words_.size());
    for (size_t w = 0; w < vocabulary.words_.size(); ++w) {
      vocabulary.idf_[w] = std::log(static_cast<double>(image_count) / std::max(images_with_word[w], 1));
    }
  }
};

BinaryVocabulary BinaryVocabulary::train(const std::vector<std::vector<BriefDescriptor>>& images,
                                         const VocabularyTrainingParams& params) {
  return VocabularyBuilder::build(images, params);
}

}  // namespace pose_graph
