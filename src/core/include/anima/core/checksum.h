#pragma once
#include <cstdint>
#include <span>

namespace anima {
// CRC-32 (IEEE 802.3, reflected, as zlib computes it). Used by the .anima format.
std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t seed = 0);
}  // namespace anima
