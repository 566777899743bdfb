// Zip reader; see zip.hpp for the scope and the hostile-input rules. Record layouts from PKWARE
// APPNOTE.TXT 6.3 §4.3.7 (local header), §4.3.12 (central directory), §4.3.16 (end record).
#include "zip.hpp"

#include "errors.hpp"

#include <zlib.h>

#include <algorithm>

namespace frethand::io {
namespace {

constexpr std::uint32_t kLocalSig = 0x04034b50;
constexpr std::uint32_t kCentralSig = 0x02014b50;
constexpr std::uint32_t kEndSig = 0x06054b50;
constexpr std::size_t kLocalSize = 30;
constexpr std::size_t kCentralSize = 46;
constexpr std::size_t kEndSize = 22;
constexpr std::uint64_t kMaxDeflateRatio = 1032; // zlib technical details: deflate's limit

struct Entry {
  std::string name;
  std::uint16_t flags = 0;
  std::uint16_t method = 0;
  std::uint32_t crc = 0;
  std::uint32_t compressed = 0;
  std::uint32_t uncompressed = 0;
  std::uint32_t local_offset = 0;
  std::size_t record_offset = 0; // where its central directory record starts (for errors)
};

class Bytes {
public:
  Bytes(const std::vector<std::uint8_t>& data, const std::string& path) : d_(data), path_(path) {}
  std::size_t size() const { return d_.size(); }
  void need(std::size_t at, std::size_t n, const char* what) const {
    if (at > d_.size() || n > d_.size() - at)
      fail_at_offset(path_, std::min(at, d_.size()), std::string("truncated ") + what);
  }
  std::uint16_t u16(std::size_t at) const {
    return static_cast<std::uint16_t>(d_[at] | (d_[at + 1] << 8));
  }
  std::uint32_t u32(std::size_t at) const {
    return static_cast<std::uint32_t>(d_[at]) | (static_cast<std::uint32_t>(d_[at + 1]) << 8) |
           (static_cast<std::uint32_t>(d_[at + 2]) << 16) |
           (static_cast<std::uint32_t>(d_[at + 3]) << 24);
  }
  const std::uint8_t* ptr(std::size_t at) const { return d_.data() + at; }
  [[noreturn]] void fail(std::size_t at, const std::string& msg) const {
    fail_at_offset(path_, at, msg);
  }

private:
  const std::vector<std::uint8_t>& d_;
  const std::string& path_;
};

// The end record sits in the last 22 + 65535 (comment) bytes; search backwards for its signature.
std::size_t find_end_record(const Bytes& b) {
  if (b.size() < kEndSize) b.fail(0, "not a zip archive (too short for an end record)");
  const std::size_t last = b.size() - kEndSize;
  const std::size_t first = last > 0xffff ? last - 0xffff : 0;
  for (std::size_t at = last + 1; at-- > first;) {
    if (b.u32(at) == kEndSig && at + kEndSize + b.u16(at + 20) <= b.size()) return at;
  }
  b.fail(0, "not a zip archive (no end of central directory record)");
}

std::vector<Entry> read_directory(const Bytes& b) {
  const std::size_t end = find_end_record(b);
  const std::uint16_t disk = b.u16(end + 4), cd_disk = b.u16(end + 6);
  const std::uint16_t count = b.u16(end + 10);
  const std::uint32_t cd_size = b.u32(end + 12), cd_offset = b.u32(end + 16);
  if (disk != 0 || cd_disk != 0 || b.u16(end + 8) != count)
    b.fail(end, "multi-disk zip archives are not supported");
  if (count == 0xffff || cd_offset == 0xffffffffu) b.fail(end, "zip64 archives are not supported");
  b.need(cd_offset, cd_size, "central directory");
  // Each record is at least 46 bytes, so `count` is bounded by the directory size.
  if (static_cast<std::uint64_t>(count) * kCentralSize > cd_size)
    b.fail(end, "central directory too small for its entry count");

  std::vector<Entry> entries;
  entries.reserve(count);
  std::size_t at = cd_offset;
  const std::size_t cd_end = static_cast<std::size_t>(cd_offset) + cd_size;
  for (std::uint16_t i = 0; i < count; ++i) {
    if (at + kCentralSize > cd_end) b.fail(at, "central directory record past its end");
    if (b.u32(at) != kCentralSig) b.fail(at, "bad central directory signature");
    Entry e;
    e.record_offset = at;
    e.flags = b.u16(at + 8);
    e.method = b.u16(at + 10);
    e.crc = b.u32(at + 16);
    e.compressed = b.u32(at + 20);
    e.uncompressed = b.u32(at + 24);
    const std::size_t name_len = b.u16(at + 28), extra_len = b.u16(at + 30),
                      comment_len = b.u16(at + 32);
    e.local_offset = b.u32(at + 42);
    const std::size_t record_len = kCentralSize + name_len + extra_len + comment_len;
    if (at + record_len > cd_end) b.fail(at, "central directory record past its end");
    e.name.assign(reinterpret_cast<const char*>(b.ptr(at + kCentralSize)), name_len);
    entries.push_back(std::move(e));
    at += record_len;
  }
  return entries;
}

std::vector<std::uint8_t> inflate_raw(const Bytes& b, std::size_t data_at, const Entry& e) {
  std::vector<std::uint8_t> out(e.uncompressed);
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) b.fail(data_at, "zlib could not start inflating");
  z.next_in = const_cast<Bytef*>(b.ptr(data_at));
  z.avail_in = e.compressed;
  // One spare byte detects a stream that decodes to more than the declared size.
  std::uint8_t spare = 0;
  z.next_out = out.empty() ? &spare : out.data();
  z.avail_out = out.empty() ? 1 : static_cast<uInt>(out.size());
  int rc = inflate(&z, Z_FINISH);
  if (rc == Z_BUF_ERROR && z.avail_out == 0 && !out.empty()) {
    z.next_out = &spare;
    z.avail_out = 1;
    rc = inflate(&z, Z_FINISH);
    if (z.avail_out == 0) rc = Z_DATA_ERROR;
  }
  const std::size_t consumed = z.total_in;
  const std::size_t produced = z.total_out;
  inflateEnd(&z);
  if (rc != Z_STREAM_END || produced != out.size())
    b.fail(data_at + consumed, "corrupt deflate data in zip entry '" + e.name + "'");
  return out;
}

} // namespace

std::vector<std::string> zip_entry_names(const std::vector<std::uint8_t>& archive,
                                         const std::string& path_for_errors) {
  const Bytes b(archive, path_for_errors);
  std::vector<std::string> names;
  for (Entry& e : read_directory(b)) names.push_back(std::move(e.name));
  return names;
}

bool zip_has_entry(const std::vector<std::uint8_t>& archive, const std::string& entry_name) {
  try {
    const std::vector<std::string> names = zip_entry_names(archive, "");
    return std::find(names.begin(), names.end(), entry_name) != names.end();
  } catch (const ParseError&) {
    return false;
  }
}

std::vector<std::uint8_t> zip_extract(const std::vector<std::uint8_t>& archive,
                                      const std::string& entry_name,
                                      const std::string& path_for_errors) {
  const Bytes b(archive, path_for_errors);
  const std::vector<Entry> entries = read_directory(b);
  const auto it = std::find_if(entries.begin(), entries.end(),
                               [&](const Entry& e) { return e.name == entry_name; });
  if (it == entries.end()) b.fail(0, "zip archive has no entry '" + entry_name + "'");
  const Entry& e = *it;
  if (e.flags & 0x1) b.fail(e.record_offset, "encrypted zip entry '" + e.name + "'");

  const std::size_t local = e.local_offset;
  b.need(local, kLocalSize, "local file header");
  if (b.u32(local) != kLocalSig) b.fail(local, "bad local file header signature");
  // The local name/extra lengths may differ from the central ones; the local ones place the data.
  const std::size_t data_at = local + kLocalSize + b.u16(local + 26) + b.u16(local + 28);
  b.need(data_at, e.compressed, "zip entry data");

  if (e.uncompressed > kMaxEntryBytes)
    b.fail(e.record_offset,
           "zip entry '" + e.name + "' too large (" + std::to_string(e.uncompressed) + " bytes)");
  std::vector<std::uint8_t> out;
  if (e.method == 0) {
    if (e.compressed != e.uncompressed)
      b.fail(e.record_offset, "stored zip entry with different sizes");
    out.assign(b.ptr(data_at), b.ptr(data_at) + e.compressed);
  } else if (e.method == 8) {
    if (e.uncompressed > kMaxDeflateRatio * e.compressed + 64)
      b.fail(e.record_offset, "zip entry '" + e.name + "' claims an impossible expansion");
    out = inflate_raw(b, data_at, e);
  } else {
    b.fail(e.record_offset, "zip compression method " + std::to_string(e.method) +
                                " is not supported (only stored and deflate)");
  }
  const uLong crc = crc32(0L, out.empty() ? Z_NULL : out.data(), static_cast<uInt>(out.size()));
  if (crc != e.crc) b.fail(data_at, "CRC-32 mismatch in zip entry '" + e.name + "'");
  return out;
}

} // namespace frethand::io
