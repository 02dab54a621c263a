#pragma once
// Whole-file I/O with clear errors. Writing goes to a temporary file that is renamed into
// place, so a failed write never leaves half a file behind.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "anima/core/result.h"

namespace anima {

Result<std::vector<std::uint8_t>> read_file(const std::filesystem::path& path);
Status write_file_atomic(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);

// Lower-case extension with the dot (".gltf"), or "" when there is none.
std::string extension_of(const std::filesystem::path& path);

}  // namespace anima
