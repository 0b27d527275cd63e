// BRIEF (Calonder et al., ECCV 2010): 256 binary intensity tests inside a smoothed square patch
// around a keypoint. The test pattern is drawn once, deterministically, from a seed: the same seed
// gives the same pattern on every platform (the vocabulary depends on it).
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace pose_graph {

struct BriefDescriptor {
  static constexpr int kBits = 256;
  static constexpr int kBytes = kBits / 8;
  std::array<std::uint64_t, 4> words{};  // bit i of the descriptor = bit (i % 64) of words[i / 64]

  bool bit(int i) const { return (words[i >> 6] >> (i & 63)) & 1u; }
  void setBit(int i) { words[i >> 6] |= std::uint64_t{1} << (i & 63); }
  bool operator==(const BriefDescriptor& other) const { return words == other.words; }
};

// Bits set in x. Without -mpopcnt, __builtin_popcountll is a libgcc call (a table walk); this
// branch-free bit sum is inlined and several times faster there.
inline int popcount64(std::uint64_t x) {
#if defined(__POPCNT__)
  return __builtin_popcountll(x);
#else
  x = x - ((x >> 1) & 0x5555555555555555ull);
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0full;
  return static_cast<int>((x * 0x0101010101010101ull) >> 56);
#endif
}

inline int hammingDistance(const BriefDescriptor& a, const BriefDescriptor& b) {
  return popcount64(a.words[0] ^ b.words[0]) + popcount64(a.words[1] ^ b.words[1]) +
         popcount64(a.words[2] ^ b.words[2]) + popcount64(a.words[3] ^ b.words[3]);
}

struct BriefParams {
  int patch_size = 48;          // side of the square patch the test points lie in (px)
  int smoothing_kernel = 9;     // Gaussian kernel side before the tests (px, odd)
  double smoothing_sigma = 2.0; // px; BRIEF's recommended pre-smoothing
  std::uint32_t pattern_seed = 20100905;
};

// One binary test: bit = I(p1) < I(p2), offsets relative to the keypoint (px).
struct BriefTest {
  int x1, y1, x2, y2;
};

// Draws the 256 test pairs i.i.d. from an isotropic Gaussian of sigma = patch_size / 5, clipped to
// the patch (BRIEF's sampling strategy G II). Uses only mt19937's raw output (standard-defined),
// not std:: distributions (implementation-defined), so the pattern is the same everywhere.
std::vector<BriefTest> makeBriefPattern(const BriefParams& params);

class BriefExtractor {
 public:
  explicit BriefExtractor(const BriefParams& params = BriefParams());

  // Descriptors of `points` (pixel, rounded to the nearest pixel) in the CV_8UC1 image `grey`.
  // Points near or outside the border see a mirrored image, so every point gets a descriptor.
  std::vector<BriefDescriptor> compute(const cv::Mat& grey,
                                       const std::vector<cv::Point2f>& points) const;

  const BriefParams& params() const { return params_; }
  const std::vector<BriefTest>& pattern() const { return pattern_; }

 private:
  BriefParams params_;
  std::vector<BriefTest> pattern_;
  int border_ = 0;  // mirrored margin added around the smoothed image (px)
};

}  // namespace pose_graph
