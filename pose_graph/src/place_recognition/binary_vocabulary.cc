// Vocabulary look-up, scoring and the binary file format (training is in vocabulary_training.cc).
#include "pose_graph/place_recognition/binary_vocabulary.h"

#include "binary_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

namespace pose_graph {
namespace {

constexpr char kMagic[8] = {'P', 'G', 'B', 'R', 'I', 'E', 'F', 'V'};
constexpr std::uint32_t kFormatVersion = 1;
using binary_io::append;
using ByteReader = binary_io::Reader<VocabularyError>;

}  // namespace

double l1Score(const BowVector& a, const BowVector& b) {
  double sum = 0.0;
  auto ia = a.begin();
  auto ib = b.begin();
  while (ia != a.end() && ib != b.end()) {
    if (ia->word < ib->word) {
      ++ia;
    } else if (ib->word < ia->word) {
      ++ib;
    } else {
      sum += std::abs(ia->weight) + std::abs(ib->weight) - std::abs(ia->weight - ib->weight);
      ++ia;
      ++ib;
    }
  }
  return 0.5 * sum;
}

int BinaryVocabulary::wordOf(const BriefDescriptor& descriptor) const {
  if (nodes_.empty()) throw VocabularyError("wordOf on an empty vocabulary");
  int node = 0;
  while (nodes_[node].child_count > 0) {
    const Node& parent = nodes_[node];
    int best = parent.first_child;
    int best_distance = std::numeric_limits<int>::max();
    for (int child = parent.first_child; child < parent.first_child + parent.child_count; ++child) {
      const int distance = hammingDistance(descriptor, nodes_[child].centre);
      if (distance < best_distance) {
        best_distance = distance;
        best = child;
      }
    }
    node = best;
  }
  return nodes_[node].word;
}

BowVector BinaryVocabulary::transform(const std::vector<BriefDescriptor>& descriptors) const {
  BowVector bow;
  if (descriptors.empty()) return bow;
  std::vector<int> words;
  words.reserve(descriptors.size());
  for (const BriefDescriptor& d : descriptors) words.push_back(wordOf(d));
  std::sort(words.begin(), words.end());

  const double term_frequency_unit = 1.0 / static_cast<double>(descriptors.size());
  double total = 0.0;
  for (size_t begin = 0; begin < words.size();) {
    size_t end = begin;
    while (end < words.size() && words[end] == words[begin]) ++end;
    const double weight = term_frequency_unit * static_cast<double>(end - begin) * idf_[words[begin]];
    if (weight > 0.0) {
      bow.push_back({words[begin], weight});
      total += weight;
    }
    begin = end;
  }
  for (BowEntry& entry : bow) entry.weight /= total;
  return bow;
}

bool BinaryVocabulary::operator==(const BinaryVocabulary& other) const {
  return branching_ == other.branching_ && depth_ == other.depth_ && nodes_ == other.nodes_ &&
         words_ == other.words_ && idf_ == other.idf_;
}

void BinaryVocabulary::validate(const std::string& source) const {
  auto fail = [&](const std::string& what) { throw VocabularyError(source + ": " + what); };
  if (branching_ < 2 || depth_ < 1) fail("bad branching/depth");
  if (nodes_.empty() || words_.empty()) fail("no nodes or no words");
  if (idf_.size() != words_.size()) fail("IDF table size differs from the word count");
  const int node_count = static_cast<int>(nodes_.size());
  for (int i = 0; i < node_count; ++i) {
    const Node& node = nodes_[i];
    if (node.child_count < 0 || node.child_count > branching_) fail("node with a bad child count");
    if (node.child_count > 0) {
      if (node.first_child <= i || node.first_child + node.child_count > node_count) {
        fail("node with children out of range");
      }
      if (node.word >= 0) fail("inner node carries a word");
    } else if (node.word < 0 || node.word >= wordCount() || words_[node.word] != i) {
      fail("leaf with a bad word id");
    }
  }
  for (int node : words_) {
    if (node < 0 || node >= node_count || nodes_[node].child_count != 0) fail("word without a leaf");
  }
  for (double weight : idf_) {
    if (!std::isfinite(weight) || weight < 0.0) fail("IDF weight not finite and >= 0");
  }
}

void BinaryVocabulary::save(const std::string& path) const {
  validate("vocabulary to save to " + path);
  std::string bytes(kMagic, sizeof(kMagic));
  append(bytes, kFormatVersion);
  append(bytes, static_cast<std::int32_t>(branching_));
  append(bytes, static_cast<std::int32_t>(depth_));
  append(bytes, static_cast<std::uint32_t>(nodes_.size()));
  append(bytes, static_cast<std::uint32_t>(words_.size()));
  for (const Node& node : nodes_) {
    append(bytes, node.centre.words);
    append(bytes, static_cast<std::int32_t>(node.first_child));
    append(bytes, static_cast<std::int32_t>(node.child_count));
    append(bytes, static_cast<std::int32_t>(node.word));
  }
  for (double weight : idf_) append(bytes, weight);
  binary_io::appendChecksum(bytes);

  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw VocabularyError(path + ": cannot open the vocabulary file for writing");
  file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!file) throw VocabularyError(path + ": writing the vocabulary file failed");
}

BinaryVocabulary BinaryVocabulary::load(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw VocabularyError(path + ": cannot open the vocabulary file (missing?)");
  const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (bytes.size() < sizeof(kMagic) + sizeof(std::uint64_t) ||
      std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    throw VocabularyError(path + ": not a BRIEF vocabulary file (bad magic header)");
  }
  ByteReader reader(bytes, path);
  reader.read<std::array<char, 8>>();
  const auto version = reader.read<std::uint32_t>();
  if (version != kFormatVersion) {
    throw VocabularyError(path + ": vocabulary format version " + std::to_string(version) +
                          ", this build reads version " + std::to_string(kFormatVersion));
  }
  if (!binary_io::checksumMatches(bytes)) {
    throw VocabularyError(path + ": vocabulary file is corrupt (checksum mismatch)");
  }

  BinaryVocabulary vocabulary;
  vocabulary.branching_ = reader.read<std::int32_t>();
  vocabulary.depth_ = reader.read<std::int32_t>();
  const auto node_count = reader.read<std::uint32_t>();
  const auto word_count = reader.read<std::uint32_t>();
  const size_t node_bytes = BriefDescriptor::kBytes + 3 * sizeof(std::int32_t);
  if (reader.offset() + node_count * node_bytes + word_count * sizeof(double) +
          sizeof(std::uint64_t) != bytes.size()) {
    throw VocabularyError(path + ": vocabulary file size does not match its node/word counts");
  }
  vocabulary.nodes_.resize(node_count);
  for (Node& node : vocabulary.nodes_) {
    node.centre.words = reader.read<std::array<std::uint64_t, 4>>();
    node.first_child = reader.read<std::int32_t>();
    node.child_count = reader.read<std::int32_t>();
    node.word = reader.read<std::int32_t>();
  }
  vocabulary.idf_.resize(word_count);
  for (double& weight : vocabulary.idf_) weight = reader.read<double>();
  vocabulary.words_.assign(word_count, -1);
  for (std::uint32_t i = 0; i < node_count; ++i) {
    const int word = vocabulary.nodes_[i].word;
    if (word >= 0 && word < static_cast<int>(word_count)) vocabulary.words_[word] = i;
  }
  vocabulary.validate(path);
  return vocabulary;
}

}  // namespace pose_graph
