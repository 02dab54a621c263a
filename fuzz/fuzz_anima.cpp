// libFuzzer target: io::parse_anima on arbitrary bytes.
//
// Random bytes almost never carry valid CRCs, so each input is parsed twice: as it is (header,
// table and CRC checks) and with every CRC recomputed (the structural checks behind them). A
// parse that succeeds must give a valid asset that round-trips to identical bytes.

#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "anima/core/checksum.h"
#include "anima/io/io.h"

namespace {

constexpr std::size_t kHeaderSize = 48, kEntrySize = 32, kSections = 11;

void fix_crcs(std::vector<std::uint8_t>& b) {
  const std::size_t table_end = kHeaderSize + kSections * kEntrySize;
  if (b.size() < table_end) return;
  for (std::size_t i = 0; i < kSections; ++i) {
    const std::size_t e = kHeaderSize + i * kEntrySize;
    std::uint64_t off, size;
    std::memcpy(&off, b.data() + e + 8, 8);
    std::memcpy(&size, b.data() + e + 16, 8);
    if (off > b.size() || size > b.size() - off) continue;
    const std::uint32_t crc = anima::crc32(std::span(b).subspan(off, size));
    std::memcpy(b.data() + e + 24, &crc, 4);
  }
  std::uint32_t crc = anima::crc32(std::span(b).subspan(0, 32));
  crc = anima::crc32(std::span(b).subspan(36, table_end - 36), crc);
  std::memcpy(b.data() + 32, &crc, 4);
}

void check(std::span<const std::uint8_t> bytes) {
  auto asset = anima::io::parse_anima(bytes, "fuzz.anima");
  if (!asset.has_value()) {
    if (asset.error().file != "fuzz.anima" || asset.error().what.empty()) __builtin_trap();
    return;
  }
  if (!asset->validate().has_value()) __builtin_trap();
  const std::vector<std::uint8_t> again = anima::io::serialize_anima(*asset);
  auto reread = anima::io::parse_anima(again, "fuzz.anima");
  if (!reread.has_value() || anima::io::serialize_anima(*reread) != again) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check({data, size});
  std::vector<std::uint8_t> fixed(data, data + size);
  fix_crcs(fixed);
  check(fixed);
  return 0;
}
