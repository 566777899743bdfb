// Guitar Pro 6 (.gpx): a "BCFZ" compressed (or "BCFS" plain) container holding a small sector
// file system whose file "score.gpif" is the GPIF XML (gpif.cpp). Layout as described in
// powertabeditor's source/formats/gpx/doc.rst and read by alphaTab's GpxFileSystem:
//  - BCFZ: int32 uncompressed length, then a bit stream (most significant bit first) of chunks:
//    flag 1 = back-reference (4-bit word size w, then offset and length in w bits each, least
//    significant bit first; copies min(offset, length) bytes from `offset` back), flag 0 =
//    literals (2-bit count, least significant first, then that many 8-bit bytes). It stops at
//    the declared length or at the end of the input.
//  - BCFS: 4096-byte sectors after the 4-byte header; a sector starting with int32 2 is a file
//    entry: name at +4 (127 bytes, NUL-terminated), size at +140, and from +148 a 0-terminated
//    list of int32 sector numbers holding the data.
#include "errors.hpp"
#include "formats.hpp"
#include "gpif.hpp"

#include <algorithm>
#include <cstring>

namespace frethand::io {
namespace {

constexpr std::size_t kSector = 4096;
// The largest container we unpack: GPX files are scores, not sound banks.
constexpr std::size_t kMaxContainerBytes = 64u << 20;

class BitReader {
public:
  BitReader(const Bytes& bytes, std::size_t start) : b_(bytes), pos_(start) {}
  struct End {};
  std::size_t byte_offset() const { return pos_; }
  int bit() {
    if (pos_ >= b_.size()) throw End{};
    const int v = (b_[pos_] >> (7 - used_)) & 1;
    if (++used_ == 8) {
      used_ = 0;
      ++pos_;
    }
    return v;
  }
  std::uint32_t bits(int n) { // most significant first
    std::uint32_t v = 0;
    for (int i = 0; i < n; ++i) v = (v << 1) | static_cast<std::uint32_t>(bit());
    return v;
  }
  std::uint32_t bits_reversed(int n) { // least significant first
    std::uint32_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<std::uint32_t>(bit()) << i;
    return v;
  }

private:
  const Bytes& b_;
  std::size_t pos_;
  int used_ = 0;
};

std::uint32_t u32_at(const Bytes& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | (static_cast<std::uint32_t>(b[at + 1]) << 8) |
         (static_cast<std::uint32_t>(b[at + 2]) << 16) |
         (static_cast<std::uint32_t>(b[at + 3]) << 24);
}

// The BCFS bytes after their 4-byte header.
Bytes decompress_bcfz(const std::string& path, const Bytes& in) {
  if (in.size() < 8) fail_at_offset(path, in.size(), "GPX: truncated BCFZ header");
  const std::uint32_t expected = u32_at(in, 4);
  if (expected > kMaxContainerBytes)
    fail_at_offset(path, 4,
                   "GPX: declares " + std::to_string(expected) +
                       " uncompressed bytes, more than the " + std::to_string(kMaxContainerBytes) +
                       " we unpack");
  Bytes out;
  BitReader r(in, 8);
  try {
    while (out.size() < expected) {
      if (r.bit() == 1) {
        const int word = static_cast<int>(r.bits(4));
        const std::size_t offset = r.bits_reversed(word);
        const std::size_t length = r.bits_reversed(word);
        if (offset > out.size())
          fail_at_offset(path, r.byte_offset(), "GPX: back-reference before the start of the data");
        const std::size_t from = out.size() - offset;
        out.insert(out.end(), out.begin() + static_cast<std::ptrdiff_t>(from),
                   out.begin() + static_cast<std::ptrdiff_t>(from + std::min(offset, length)));
      } else {
        const std::uint32_t n = r.bits_reversed(2);
        for (std::uint32_t i = 0; i < n; ++i) out.push_back(static_cast<std::uint8_t>(r.bits(8)));
      }
    }
  } catch (const BitReader::End&) {
    // A short stream ends the data (alphaTab reads what is there).
  }
  if (out.size() < 4 || std::memcmp(out.data(), "BCFS", 4) != 0)
    fail_at_offset(path, 8, "GPX: the decompressed data is not a BCFS container");
  out.erase(out.begin(), out.begin() + 4);
  return out;
}

// The data of the last file named score.gpif in the sector file system `fs`.
Bytes find_score(const std::string& path, const Bytes& fs) {
  Bytes score;
  bool found = false;
  for (std::size_t offset = kSector; offset + 3 < fs.size(); offset += kSector) {
    if (u32_at(fs, offset) != 2) continue;
    if (offset + 148 > fs.size())
      fail_at_offset(path, offset, "GPX: file entry cut off in the container");
    const char* name_at = reinterpret_cast<const char*>(fs.data() + offset + 4);
    const std::string name(name_at, strnlen(name_at, 127));
    const std::uint32_t size = u32_at(fs, offset + 140);
    const bool wanted = name == "score.gpif";
    if (wanted && size > fs.size())
      fail_at_offset(path, offset + 140,
                     "GPX: score.gpif claims " + std::to_string(size) +
                         " bytes, more than the container holds");
    Bytes data;
    const std::size_t entry = offset;
    for (std::size_t p = entry + 148; p + 4 <= fs.size(); p += 4) {
      const std::uint32_t sector = u32_at(fs, p);
      if (sector == 0) break;
      const std::uint64_t at = static_cast<std::uint64_t>(sector) * kSector;
      if (at >= fs.size()) break; // nothing stored there (and the scan is over)
      // The scan resumes after the file's last sector; never backwards, so it always ends.
      offset = std::max<std::size_t>(offset, static_cast<std::size_t>(at));
      if (wanted && data.size() < size) {
        const std::size_t n =
            std::min<std::size_t>(kSector, fs.size() - static_cast<std::size_t>(at));
        data.insert(data.end(), fs.begin() + static_cast<std::ptrdiff_t>(at),
                    fs.begin() + static_cast<std::ptrdiff_t>(at + n));
      }
    }
    if (!wanted) continue;
    data.resize(std::min<std::size_t>(data.size(), size));
    score = std::move(data);
    found = true;
  }
  if (!found) fail_at_offset(path, 0, "GPX: no score.gpif in the container");
  return score;
}

} // namespace

Score read_gpx(const std::string& path, const Bytes& bytes, const ReadOptions&) {
  if (bytes.size() < 4) fail_at_offset(path, 0, "GPX: truncated header");
  Bytes fs;
  if (std::memcmp(bytes.data(), "BCFZ", 4) == 0)
    fs = decompress_bcfz(path, bytes);
  else if (std::memcmp(bytes.data(), "BCFS", 4) == 0)
    fs.assign(bytes.begin() + 4, bytes.end());
  else
    fail_at_offset(path, 0, "GPX: expected a BCFZ or BCFS header");
  return read_gpif(path, find_score(path, fs));
}

} // namespace frethand::io
