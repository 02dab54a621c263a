#include "anima/core/checksum.h"

#include <limits>

#include <zlib.h>

namespace anima {

// zlib's CRC-32 (slice-by-N, several GB/s) rather than a bytewise table: it dominates .anima
// load time otherwise. zlib takes uInt lengths, so feed it in chunks.
std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t seed) {
  uLong c = seed;
  const std::uint8_t* p = bytes.data();
  std::size_t left = bytes.size();
  constexpr std::size_t kChunk = std::numeric_limits<uInt>::max() / 2;
  while (left > 0) {
    const std::size_t n = left < kChunk ? left : kChunk;
    c = ::crc32(c, p, static_cast<uInt>(n));
    p += n;
    left -= n;
  }
  return static_cast<std::uint32_t>(c);
}

}  // namespace anima
