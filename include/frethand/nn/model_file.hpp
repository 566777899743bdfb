#pragma once
// Reader of the frethand model file, format version 1 (docs/model_format.md): header,
// architecture fields, tensor table, 64-byte aligned payload, CRC-32 checksums. Every field is
// validated before use; a malformed file yields an Error (code + message), never undefined
// behaviour. This layer is the container only; model.hpp interprets a network file.
#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "frethand model files are little-endian; fp32 tensors are used in place"
#endif

namespace frethand::nn {

enum class Errc {
  ok,
  io,
  truncated,
  bad_magic,
  bad_version,
  bad_header,
  bad_checksum,
  bad_architecture,
  bad_table,
  bad_tensor,
  missing_tensor,
  unexpected_tensor,
  shape_mismatch,
  bad_value,
};

inline const char* errc_name(Errc e) {
  switch (e) {
  case Errc::ok: return "ok";
  case Errc::io: return "io";
  case Errc::truncated: return "truncated";
  case Errc::bad_magic: return "bad_magic";
  case Errc::bad_version: return "bad_version";
  case Errc::bad_header: return "bad_header";
  case Errc::bad_checksum: return "bad_checksum";
  case Errc::bad_architecture: return "bad_architecture";
  case Errc::bad_table: return "bad_table";
  case Errc::bad_tensor: return "bad_tensor";
  case Errc::missing_tensor: return "missing_tensor";
  case Errc::unexpected_tensor: return "unexpected_tensor";
  case Errc::shape_mismatch: return "shape_mismatch";
  case Errc::bad_value: return "bad_value";
  }
  return "unknown";
}

struct Error {
  Errc code = Errc::ok;
  std::string message;
};

// A value or the reason there is none.
template <class T> class Result {
public:
  Result(T value) : value_(std::move(value)) {}
  Result(Error error) : error_(std::move(error)) {}
  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  const Error& error() const { return error_; }

private:
  std::optional<T> value_;
  Error error_;
};

enum class DType : std::uint32_t { f32 = 0, f16 = 1, bf16 = 2 };

inline std::size_t dtype_size(DType d) { return d == DType::f32 ? 4 : 2; }

// IEEE binary16 -> binary32, exact for every input (subnormals, infinities, NaN).
inline float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
  const std::uint32_t exp = (h >> 10) & 0x1fu, mant = h & 0x3ffu;
  std::uint32_t bits;
  if (exp == 0) {
    const float v = std::ldexp(static_cast<float>(mant), -24);
    return sign ? -v : v;
  }
  if (exp == 31)
    bits = sign | 0x7f800000u | (mant << 13);
  else
    bits = sign | ((exp + 112u) << 23) | (mant << 13);
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

// IEEE binary32 -> binary16, rounded to nearest even (as F16C's vcvtps2ph in its default mode);
// beyond the largest half (65504) infinity, below 2^-14 a subnormal half.
inline std::uint16_t float_to_half(float f) {
  std::uint32_t x;
  std::memcpy(&x, &f, 4);
  const std::uint32_t sign = (x >> 16) & 0x8000u, ax = x & 0x7fffffffu;
  if (ax > 0x7f800000u) return static_cast<std::uint16_t>(sign | 0x7e00u);  // NaN
  if (ax >= 0x477ff000u) return static_cast<std::uint16_t>(sign | 0x7c00u); // rounds past 65504
  if (ax < 0x38800000u) {                                                   // subnormal half
    float v;
    std::memcpy(&v, &ax, 4);
    return static_cast<std::uint16_t>(sign |
                                      static_cast<std::uint32_t>(std::nearbyint(v * 16777216.f)));
  }
  std::uint32_t h = (ax >> 13) - (112u << 10); // exponent rebiased 127 -> 15, 10 mantissa bits
  const std::uint32_t rest = ax & 0x1fffu;
  if (rest > 0x1000u || (rest == 0x1000u && (h & 1u))) ++h; // a carry moves into the exponent
  return static_cast<std::uint16_t>(sign | h);
}

inline float bf16_to_float(std::uint16_t h) {
  const std::uint32_t bits = static_cast<std::uint32_t>(h) << 16;
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

namespace detail {
constexpr std::array<std::uint32_t, 256> crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xedb88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
inline std::uint32_t rd32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
inline std::uint64_t rd64(const unsigned char* p) {
  return static_cast<std::uint64_t>(rd32(p)) | static_cast<std::uint64_t>(rd32(p + 4)) << 32;
}
inline std::uint16_t rd16(const unsigned char* p) {
  return static_cast<std::uint16_t>(p[0] | p[1] << 8);
}
inline Error fail(Errc c, std::string m) { return Error{c, std::move(m)}; }
inline std::string num(std::uint64_t v) { return std::to_string(v); }
} // namespace detail

// CRC-32/ISO-HDLC (zlib.crc32); pass the previous result to continue a running checksum.
inline std::uint32_t crc32(const unsigned char* p, std::size_t n, std::uint32_t crc = 0) {
  static constexpr std::array<std::uint32_t, 256> table = detail::crc_table();
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ p[i]) & 0xffu] ^ (crc >> 8);
  return ~crc;
}

// One entry of the tensor table, pointing into the file's bytes.
struct Tensor {
  std::string name;
  DType dtype = DType::f32;
  int rank = 0;
  std::array<std::uint32_t, 4> shape{};
  std::size_t count = 0;
  const unsigned char* data = nullptr;

  float value(std::size_t i) const {
    const unsigned char* p = data + i * dtype_size(dtype);
    if (dtype == DType::f16) return half_to_float(detail::rd16(p));
    if (dtype == DType::bf16) return bf16_to_float(detail::rd16(p));
    const std::uint32_t bits = detail::rd32(p);
    float f;
    std::memcpy(&f, &bits, 4);
    return f;
  }
  std::vector<float> to_vector() const {
    std::vector<float> v(count);
    for (std::size_t i = 0; i < count; ++i) v[i] = value(i);
    return v;
  }
  // The values in place (zero-copy) when stored as fp32, else null.
  const float* f32() const {
    return dtype == DType::f32 ? reinterpret_cast<const float*>(data) : nullptr;
  }
  std::string shape_string() const {
    std::string s = "[";
    for (int i = 0; i < rank; ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
    return s + "]";
  }
};

class ModelFile {
public:
  static constexpr std::size_t header_size = 64, entry_size = 96, name_bytes = 48;
  static constexpr std::uint32_t version_supported = 1, max_tensors = 4096, max_arch = 256;
  static constexpr std::uint64_t max_elements = std::uint64_t{1} << 26;
  static constexpr std::uint64_t max_file_bytes = std::uint64_t{1} << 31;

  // Validates size bytes at data. Zero-copy when data is 64-byte aligned; otherwise one aligned
  // copy is made. The caller keeps a zero-copy buffer alive while the ModelFile is used.
  static Result<ModelFile> view(const void* data, std::size_t size) {
    ModelFile f;
    f.base_ = static_cast<const unsigned char*>(data);
    f.size_ = size;
    if (size && reinterpret_cast<std::uintptr_t>(data) % 64 != 0) {
      if (Error e = f.own(size); e.code != Errc::ok) return e;
      std::memcpy(f.owned_.get(), data, size);
    }
    if (Error e = f.parse(); e.code != Errc::ok) return e;
    return f;
  }

  static Result<ModelFile> read(const std::string& path) {
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> fp(std::fopen(path.c_str(), "rb"),
                                                       &std::fclose);
    if (!fp) return detail::fail(Errc::io, "cannot open " + path + ": " + std::strerror(errno));
    if (std::fseek(fp.get(), 0, SEEK_END) != 0)
      return detail::fail(Errc::io, "cannot seek in " + path);
    const long end = std::ftell(fp.get());
    if (end < 0) return detail::fail(Errc::io, "cannot tell the size of " + path);
    if (static_cast<std::uint64_t>(end) > max_file_bytes)
      return detail::fail(Errc::io, path + " is larger than 2 GiB");
    std::rewind(fp.get());
    ModelFile f;
    f.size_ = static_cast<std::size_t>(end);
    if (Error e = f.own(f.size_); e.code != Errc::ok) return e;
    if (f.size_ && std::fread(f.owned_.get(), 1, f.size_, fp.get()) != f.size_)
      return detail::fail(Errc::io, "cannot read " + path);
    if (Error e = f.parse(); e.code != Errc::ok) return e;
    return f;
  }

  std::uint32_t version() const { return version_; }
  const std::vector<std::uint32_t>& arch() const { return arch_; }
  const std::vector<Tensor>& tensors() const { return tensors_; }
  const Tensor* find(std::string_view name) const {
    for (const Tensor& t : tensors_)
      if (t.name == name) return &t;
    return nullptr;
  }
  // Whether the bytes were copied (file read, or an unaligned memory buffer).
  bool copied() const { return owned_ != nullptr; }
  const unsigned char* bytes() const { return base_; }
  std::size_t size() const { return size_; }

private:
  struct Free {
    void operator()(unsigned char* p) const noexcept { std::free(p); }
  };

  Error own(std::size_t size) {
    owned_.reset(static_cast<unsigned char*>(std::aligned_alloc(64, (size + 63) / 64 * 64 + 64)));
    if (!owned_) return detail::fail(Errc::io, "out of memory for " + detail::num(size) + " bytes");
    base_ = owned_.get();
    return {};
  }

  static bool zero(const unsigned char* p, std::size_t n) {
    return std::all_of(p, p + n, [](unsigned char c) { return c == 0; });
  }

  Error parse() {
    using detail::fail;
    using detail::num;
    const unsigned char* b = base_;
    if (size_ < header_size)
      return fail(Errc::truncated, "file has " + num(size_) + " bytes, the header alone needs 64");
    if (std::memcmp(b, "FRETHAND", 8) != 0)
      return fail(Errc::bad_magic, "not a frethand model file (magic is not FRETHAND)");
    version_ = detail::rd32(b + 8);
    if (version_ != version_supported)
      return fail(Errc::bad_version, "format version " + num(version_) + ", this reader reads 1");
    const std::uint32_t hsize = detail::rd32(b + 12), arch_offset = detail::rd32(b + 16),
                        arch_count = detail::rd32(b + 20), table_offset = detail::rd32(b + 24),
                        count = detail::rd32(b + 28);
    const std::uint64_t payload_offset = detail::rd64(b + 32), payload_size = detail::rd64(b + 40),
                        file_size = detail::rd64(b + 48);
    if (hsize != header_size) return fail(Errc::bad_header, "header_size " + num(hsize) + " != 64");
    if (file_size > size_)
      return fail(Errc::truncated, "header says " + num(file_size) + " bytes, got " + num(size_));
    if (file_size < size_)
      return fail(Errc::bad_header, num(size_ - file_size) + " bytes after the declared end");
    if (arch_offset != header_size)
      return fail(Errc::bad_header, "arch_offset " + num(arch_offset) + " != 64");
    if (arch_count > max_arch)
      return fail(Errc::bad_header, "arch_count " + num(arch_count) + " > 256");
    const std::uint64_t arch_end = arch_offset + 4ull * arch_count;
    if (table_offset % 8 != 0 || table_offset < arch_end)
      return fail(Errc::bad_header, "table_offset " + num(table_offset) +
                                        " must be a multiple of 8 at or after " + num(arch_end));
    if (count > max_tensors)
      return fail(Errc::bad_header, "tensor_count " + num(count) + " > 4096");
    const std::uint64_t table_end = table_offset + entry_size * count;
    if (payload_offset % 64 != 0 || payload_offset < table_end || payload_offset > file_size)
      return fail(Errc::bad_header, "payload_offset " + num(payload_offset) +
                                        " must be a multiple of 64 between " + num(table_end) +
                                        " and the file size " + num(file_size));
    if (payload_size != file_size - payload_offset)
      return fail(Errc::bad_header, "payload_size " + num(payload_size) + " != file size " +
                                        num(file_size) + " - payload_offset " +
                                        num(payload_offset));
    if (!zero(b + arch_end, table_offset - arch_end) ||
        !zero(b + table_end, payload_offset - table_end))
      return fail(Errc::bad_header, "padding between regions is not zero");
    const std::uint32_t meta = crc32(b + header_size, payload_offset - header_size, crc32(b, 56));
    if (meta != detail::rd32(b + 60))
      return fail(Errc::bad_checksum, "header/table checksum mismatch (meta_crc32)");
    if (crc32(b + payload_offset, payload_size) != detail::rd32(b + 56))
      return fail(Errc::bad_checksum, "payload checksum mismatch (payload_crc32)");

    for (std::uint32_t i = 0; i < arch_count; ++i)
      arch_.push_back(detail::rd32(b + arch_offset + 4 * i));
    const unsigned char* payload = b + payload_offset;
    std::vector<std::pair<std::uint64_t, std::uint64_t>> spans;
    for (std::uint32_t i = 0; i < count; ++i) {
      const unsigned char* e = b + table_offset + entry_size * i;
      Tensor t;
      if (Error err = entry(e, i, payload, payload_size, t); err.code != Errc::ok) return err;
      if (find(t.name)) return fail(Errc::bad_table, "tensor name " + t.name + " appears twice");
      spans.emplace_back(static_cast<std::uint64_t>(t.data - payload),
                         t.count * dtype_size(t.dtype));
      tensors_.push_back(std::move(t));
    }
    std::sort(spans.begin(), spans.end());
    for (std::size_t i = 1; i < spans.size(); ++i)
      if (spans[i].first < spans[i - 1].first + spans[i - 1].second)
        return fail(Errc::bad_table, "tensors overlap at payload offset " + num(spans[i].first));
    for (const Tensor& t : tensors_)
      for (std::size_t k = 0; k < t.count; ++k)
        if (!std::isfinite(t.value(k)))
          return fail(Errc::bad_value, t.name + "[" + num(k) + "] is not finite");
    return {};
  }

  static Error entry(const unsigned char* e, std::uint32_t index, const unsigned char* payload,
                     std::uint64_t payload_size, Tensor& t) {
    using detail::fail;
    using detail::num;
    const std::string where = "tensor #" + num(index);
    const void* nul = std::memchr(e, 0, name_bytes);
    const std::size_t len = nul ? static_cast<const unsigned char*>(nul) - e : name_bytes;
    if (len == 0 || len >= name_bytes || !zero(e + len, name_bytes - len))
      return fail(Errc::bad_table, where + ": name must be 1..47 characters, NUL-padded");
    for (std::size_t k = 0; k < len; ++k) {
      const unsigned char c = e[k];
      if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.'))
        return fail(Errc::bad_table, where + ": name has a character outside [a-z0-9_.]");
    }
    t.name.assign(reinterpret_cast<const char*>(e), len);
    const std::uint32_t dtype = detail::rd32(e + 48), rank = detail::rd32(e + 52);
    if (dtype > 2) return fail(Errc::bad_tensor, t.name + ": dtype " + num(dtype) + " unknown");
    if (rank < 1 || rank > 4) return fail(Errc::bad_tensor, t.name + ": rank " + num(rank));
    t.dtype = static_cast<DType>(dtype);
    t.rank = static_cast<int>(rank);
    std::uint64_t n = 1;
    for (std::uint32_t k = 0; k < 4; ++k) {
      t.shape[k] = detail::rd32(e + 56 + 4 * k);
      if (k < rank && (t.shape[k] < 1 || t.shape[k] > max_elements))
        return fail(Errc::bad_tensor, t.name + ": dimension " + num(k) + " is " + num(t.shape[k]));
      if (k >= rank && t.shape[k] != 0)
        return fail(Errc::bad_tensor, t.name + ": unused dimension " + num(k) + " is not 0");
      if (k < rank) n *= t.shape[k];
      if (n > max_elements) return fail(Errc::bad_tensor, t.name + ": more than 2^26 elements");
    }
    const std::uint64_t offset = detail::rd64(e + 72), nbytes = detail::rd64(e + 80);
    if (nbytes != n * dtype_size(t.dtype))
      return fail(Errc::bad_tensor,
                  t.name + ": nbytes " + num(nbytes) + " does not match shape " + t.shape_string());
    if (offset % 64 != 0 || offset > payload_size || nbytes > payload_size - offset)
      return fail(Errc::bad_tensor,
                  t.name + ": offset " + num(offset) + " not 64-aligned or past the payload end");
    if (detail::rd64(e + 88) != 0) return fail(Errc::bad_tensor, t.name + ": reserved is not 0");
    t.count = static_cast<std::size_t>(n);
    t.data = payload + offset;
    return {};
  }

  std::unique_ptr<unsigned char, Free> owned_;
  const unsigned char* base_ = nullptr;
  std::size_t size_ = 0;
  std::uint32_t version_ = 0;
  std::vector<std::uint32_t> arch_;
  std::vector<Tensor> tensors_;
};

} // namespace frethand::nn
