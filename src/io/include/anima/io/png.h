#pragma once
// PNG encoding of anima::Image (RGBA8, top row first), shared by the glb exporter and the
// renderer's picture output.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "anima/core/result.h"
#include "anima/skin/mesh.h"

namespace anima::io {

// Encodes a PNG in memory; fails on an empty image or a pixel buffer that does not match its size.
Result<std::vector<std::uint8_t>> encode_png(const Image& image);

// Writes a PNG atomically: a failed write leaves no half file.
Status write_png(const Image& image, const std::filesystem::path& path);

}  // namespace anima::io
