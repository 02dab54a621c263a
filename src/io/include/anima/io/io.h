#pragma once
// Loading and saving assets. Every importer produces the same data model (anima::Asset) and
// validates it before returning; nothing half-built escapes. Repairs an importer makes to
// imperfect input (missing ticks per second, keys not starting at 0, out-of-range weights, ...)
// are listed in the ImportReport so tools can print them on stderr.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "anima/compress/compress.h"
#include "anima/compress/packed.h"
#include "anima/core/result.h"
#include "anima/skin/asset.h"

namespace anima::io {

struct ImportReport {
  std::vector<std::string> repairs;  // one sentence each: what was wrong and what was done
};

// Picks the importer by extension (and magic bytes for .anima / .glb):
//   .anima -> load_anima; .gltf/.glb -> load_gltf; .x .bvh .fbx .dae (and others Assimp reads) -> load_assimp.
Result<Asset> load(const std::filesystem::path& path, ImportReport* report = nullptr);

// glTF 2.0 through tinygltf: skins, node hierarchy above the skeleton, meshes, morph targets,
// T/R/S and weight animation with STEP/LINEAR/CUBICSPLINE, several clips per file.
Result<Asset> load_gltf(const std::filesystem::path& path, ImportReport* report = nullptr);
// Same from memory: a .glb, or .gltf JSON whose buffers are embedded (data URIs); external
// buffer URIs are resolved against base_dir when it is not empty, refused otherwise.
Result<Asset> parse_gltf(std::span<const std::uint8_t> bytes, const std::string& name,
                         const std::filesystem::path& base_dir = {}, ImportReport* report = nullptr);

// DirectX .x (text/binary/compressed), BVH, FBX, Collada and other formats through Assimp.
Result<Asset> load_assimp(const std::filesystem::path& path, ImportReport* report = nullptr);

// anima's own binary format (docs/FORMAT.md). parse_anima validates every count and offset.
// Clip events are stored with their clips. load_anima / parse_anima read the asset of any
// .anima file; compressed and packed clip blocks in it are CRC-checked but not decoded.
Result<Asset> load_anima(const std::filesystem::path& path);
Result<Asset> parse_anima(std::span<const std::uint8_t> bytes, const std::string& name = "<memory>");
std::vector<std::uint8_t> serialize_anima(const Asset& asset);
Status save_anima(const Asset& asset, const std::filesystem::path& path);

// A whole .anima file: the asset plus runtime clips built from it. Compress types live above
// skin, so they are kept beside the Asset rather than in it. Every block belongs to the asset's
// skeleton (same joint count); raw clips are optional (a file may hold only compressed ones).
struct AnimaFile {
  Asset asset;
  std::vector<CompressedClip> compressed;
  std::vector<PackedClip> packed;
};
// Reads everything, each block validated by CompressedClip / PackedClip::from_bytes; errors name
// the block ("section 'compressed_clip' #1 byte 4096, compressed clip: ...").
Result<AnimaFile> load_anima_file(const std::filesystem::path& path);
Result<AnimaFile> parse_anima_file(std::span<const std::uint8_t> bytes, const std::string& name = "<memory>");
// Without blocks and events the bytes are those of serialize_anima(asset) (a version 1 file).
std::vector<std::uint8_t> serialize_anima(const Asset& asset, std::span<const CompressedClip> compressed,
                                          std::span<const PackedClip> packed = {});
std::vector<std::uint8_t> serialize_anima(const AnimaFile& file);
// Validates the asset and the blocks (non-empty, the skeleton's joint count), then writes
// atomically: a failed save leaves no file behind.
Status save_anima(const Asset& asset, std::span<const CompressedClip> compressed, std::span<const PackedClip> packed,
                  const std::filesystem::path& path);
Status save_anima(const AnimaFile& file, const std::filesystem::path& path);

// Binary glTF 2.0 export of skeleton, meshes, materials/images and clips.
Result<std::vector<std::uint8_t>> serialize_glb(const Asset& asset);
Status save_glb(const Asset& asset, const std::filesystem::path& path);

// Saves by extension: .anima or .glb.
Status save(const Asset& asset, const std::filesystem::path& path);

}  // namespace anima::io
