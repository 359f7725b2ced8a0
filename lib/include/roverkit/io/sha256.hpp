#pragma once
/// @file SHA-256 (FIPS 180-4). dataset.yaml records the SHA-256 of the plan and of the rover config
/// (hardware.md section 5), so that `drive-rover --resume` can refuse a plan that changed.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace roverkit::io {

/// Incremental SHA-256: update() any number of times, then digest() once.
class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t size);
  void update(std::string_view data) { update(data.data(), data.size()); }
  /// Pads, finishes and returns the 32-byte digest; the object is then reset for a new message.
  std::array<std::uint8_t, 32> digest();
  /// digest() as 64 lower-case hex digits.
  std::string hex_digest();

 private:
  void reset();
  void compress(const std::uint8_t* block);
  std::array<std::uint32_t, 8> h_{};
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;       ///< bytes waiting in buffer_
  std::uint64_t total_bytes_ = 0;  ///< message length so far
};

/// SHA-256 of `data` as 64 lower-case hex digits.
std::string sha256_hex(std::string_view data);
/// SHA-256 of a file's bytes as 64 lower-case hex digits. Throws InputError when it is missing or
/// cannot be read.
std::string sha256_file_hex(const std::filesystem::path& path);
/// True for 64 lower-case hex digits (what sha256_hex returns).
bool is_sha256_hex(std::string_view text);

}  // namespace roverkit::io
