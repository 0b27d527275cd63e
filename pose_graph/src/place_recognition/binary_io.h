// Little helpers of the place-recognition binary files (vocabulary, keyframe store): fixed-size
// little-endian fields appended to / read from a byte buffer, FNV-1a checksum. Internal header.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

namespace pose_graph {
namespace binary_io {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the place-recognition files are little-endian and written by memcpy");

inline std::uint64_t fnv1a(const char* data, size_t size) {
  std::uint64_t hash = 1469598103934665603ull;
  for (size_t i = 0; i < size; ++i) {
    hash ^= static_cast<unsigned char>(data[i]);
    hash *= 1099511628211ull;
  }
  return hash;
}

template <typename T>
void append(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

// Appends the checksum of everything before it.
inline void appendChecksum(std::string& out) { append(out, fnv1a(out.data(), out.size())); }

inline bool checksumMatches(const std::string& bytes) {
  if (bytes.size() < sizeof(std::uint64_t)) return false;
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - sizeof(stored), sizeof(stored));
  return stored == fnv1a(bytes.data(), bytes.size() - sizeof(stored));
}

// Reads fields in order; running past the end throws Error("<path>: ... truncated").
template <typename Error>
class Reader {
 public:
  Reader(const std::string& bytes, const std::string& path) : bytes_(bytes), path_(path) {}
  template <typename T>
  T read() {
    if (offset_ + sizeof(T) > bytes_.size()) throw Error(path_ + ": file is truncated");
    T value;
    std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }
  size_t offset() const { return offset_; }

 private:
  const std::string& bytes_;
  const std::string& path_;
  size_t offset_ = 0;
};

}  // namespace binary_io
}  // namespace pose_graph
