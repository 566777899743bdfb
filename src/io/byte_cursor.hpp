// A reader over a byte buffer for the binary tab formats: little-endian (GP3-5, the GPX container)
// and big-endian (Standard MIDI Files). Every read is bounds-checked; running past the end, and
// any count that cannot fit in the bytes left, ends in one ParseError line
// "FILE: offset N: message" (reader.hpp), never in UB.
#pragma once

#include "errors.hpp"

#include <cstdint>
#include <string>

namespace frethand::io {

class ByteCursor {
public:
  ByteCursor(const std::string& path, const std::uint8_t* data, std::size_t size)
      : path_(path), data_(data), size_(size) {}
  // The bytes [begin, end) of `data`, with offsets in errors counted from data[0]: a part of a
  // file read on its own, which `part` names in errors ("a track chunk").
  ByteCursor(const std::string& path, const std::uint8_t* data, std::size_t begin, std::size_t end,
             const char* part)
      : path_(path), data_(data), size_(end), pos_(begin), part_(part) {}

  std::size_t remaining() const { return size_ - pos_; }
  std::size_t position() const { return pos_; }
  const std::string& path() const { return path_; }

  [[noreturn]] void fail(const std::string& message) const { fail_at_offset(path_, pos_, message); }

  void need(std::size_t n, const char* what) const {
    if (n > remaining()) fail(std::string("unexpected end of ") + part_ + " reading " + what);
  }
  void skip(std::size_t n, const char* what) {
    need(n, what);
    pos_ += n;
  }

  std::uint8_t u8(const char* what) {
    need(1, what);
    return data_[pos_++];
  }
  std::int8_t i8(const char* what) { return static_cast<std::int8_t>(u8(what)); }
  std::int16_t i16(const char* what) {
    need(2, what);
    const auto v = static_cast<std::uint16_t>(data_[pos_] | (data_[pos_ + 1] << 8));
    pos_ += 2;
    return static_cast<std::int16_t>(v);
  }
  std::int32_t i32(const char* what) {
    need(4, what);
    const std::uint32_t v = static_cast<std::uint32_t>(data_[pos_]) |
                            (static_cast<std::uint32_t>(data_[pos_ + 1]) << 8) |
                            (static_cast<std::uint32_t>(data_[pos_ + 2]) << 16) |
                            (static_cast<std::uint32_t>(data_[pos_ + 3]) << 24);
    pos_ += 4;
    return static_cast<std::int32_t>(v);
  }

  std::uint16_t u16be(const char* what) {
    need(2, what);
    const auto v = static_cast<std::uint16_t>((data_[pos_] << 8) | data_[pos_ + 1]);
    pos_ += 2;
    return v;
  }
  std::uint32_t u32be(const char* what) {
    need(4, what);
    const std::uint32_t v = (static_cast<std::uint32_t>(data_[pos_]) << 24) |
                            (static_cast<std::uint32_t>(data_[pos_ + 1]) << 16) |
                            (static_cast<std::uint32_t>(data_[pos_ + 2]) << 8) |
                            static_cast<std::uint32_t>(data_[pos_ + 3]);
    pos_ += 4;
    return v;
  }

  // A count read from the file, refused when negative or when `count` items of at least
  // `min_item_bytes` each cannot fit in the rest of the file (a lying length never allocates).
  std::size_t count(const char* what, std::size_t min_item_bytes) {
    const std::size_t at = pos_;
    const std::int32_t n = i32(what);
    if (n < 0 || static_cast<std::uint64_t>(n) * min_item_bytes > remaining())
      fail_at_offset(path_, at,
                     std::string(what) + " " + std::to_string(n) + " does not fit in the " +
                         std::to_string(remaining()) + " bytes left");
    return static_cast<std::size_t>(n);
  }

  // `n` raw bytes as a string (names are Latin-1/UTF-8; they are only carried, not decoded).
  std::string text(std::size_t n, const char* what) {
    need(n, what);
    std::string s(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
    return s;
  }

private:
  std::string path_;
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  const char* part_ = "file";
};

} // namespace frethand::io
