#include "roverkit/io/crc32.hpp"

#include <array>

namespace roverkit::io {

namespace {

// One entry per byte value: the reflected polynomial applied over 8 bits (Sarwate's table).
constexpr std::array<std::uint32_t, 256> make_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    table[n] = c;
  }
  return table;
}

constexpr std::array<std::uint32_t, 256> kTable = make_table();
static_assert(kTable[1] == 0x77073096u, "CRC-32 table");
static_assert(kTable[255] == 0x2D02EF8Du, "CRC-32 table");

}  // namespace

std::uint32_t crc32_update(std::uint32_t crc, const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint32_t c = crc ^ 0xFFFFFFFFu;  // undo the previous final xor, as zlib's crc32() does
  for (std::size_t i = 0; i < size; ++i) c = kTable[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::uint32_t crc32_update(std::uint32_t crc, std::string_view data) {
  return crc32_update(crc, data.data(), data.size());
}

std::string crc32_hex(std::uint32_t crc) {
  static const char* digits = "0123456789ABCDEF";
  std::string s(8, '0');
  for (int i = 7; i >= 0; --i) {
    s[static_cast<std::size_t>(i)] = digits[crc & 0xFu];
    crc >>= 4;
  }
  return s;
}

}  // namespace roverkit::io
