// A small zip reader (PKWARE APPNOTE 6.3: end of central directory, central directory, local
// headers; methods 0 stored and 8 deflate through zlib's raw inflate). Enough for GP7/8 `.gp`
// and MusicXML `.mxl`; no zip64, encryption or multi-disk archives.
//
// Hostile-input rules: every offset and length is bounds-checked against the archive, the
// uncompressed size is capped before anything is allocated (deflate cannot expand more than
// 1032:1, and never past kMaxEntryBytes), and the CRC-32 must match.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace frethand::io {

// The largest entry zip_extract will return; larger ones are reported, not allocated.
inline constexpr std::uint64_t kMaxEntryBytes = 256ull << 20;

// The bytes of entry `entry_name` (exact, case-sensitive path inside the archive). Throws
// ParseError "PATH: offset N: message" (PATH = path_for_errors) when the archive is malformed or
// the entry is missing.
std::vector<std::uint8_t> zip_extract(const std::vector<std::uint8_t>& archive,
                                      const std::string& entry_name,
                                      const std::string& path_for_errors);

// Whether the archive's central directory lists `entry_name`; false (no throw) for any input
// that is not a readable zip.
bool zip_has_entry(const std::vector<std::uint8_t>& archive, const std::string& entry_name);

// The names in the central directory, in stored order; throws like zip_extract.
std::vector<std::string> zip_entry_names(const std::vector<std::uint8_t>& archive,
                                         const std::string& path_for_errors);

} // namespace frethand::io
