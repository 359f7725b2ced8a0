#pragma once
/// @file CRC-32 as IEEE 802.3, zlib and PNG compute it: reflected polynomial 0xEDB88320, initial
/// value and final xor 0xFFFFFFFF (the check value of "123456789" is 0xCBF43926). Table-driven,
/// and incremental in zlib's style: crc32_update(crc32_update(0, a), b) == crc32(a + b).
/// The journal (events.log, hardware.md section 5) seals each record with it.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace roverkit::io {

/// CRC-32 of `size` bytes continued from `crc`, the CRC of what came before (0 for nothing).
std::uint32_t crc32_update(std::uint32_t crc, const void* data, std::size_t size);
/// CRC-32 of `data` continued from `crc` (0 to start).
std::uint32_t crc32_update(std::uint32_t crc, std::string_view data);
/// CRC-32 of `data`.
inline std::uint32_t crc32(std::string_view data) { return crc32_update(0, data); }

/// Incremental CRC-32, for data that arrives in pieces.
class Crc32 {
 public:
  void update(const void* data, std::size_t size) { crc_ = crc32_update(crc_, data, size); }
  void update(std::string_view data) { crc_ = crc32_update(crc_, data); }
  /// The CRC of everything passed to update() so far (0 for nothing).
  std::uint32_t value() const { return crc_; }
  void reset() { crc_ = 0; }

 private:
  std::uint32_t crc_ = 0;
};

/// Eight upper-case hex digits, zero-padded ("CBF43926"), as the journal writes a CRC.
std::string crc32_hex(std::uint32_t crc);

}  // namespace roverkit::io
