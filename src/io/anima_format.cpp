// The .anima binary format: writer and validating reader. docs/FORMAT.md is the specification;
// the constants below must match its tables.
//
// Reading never trusts a number before checking it against the bytes actually present, so a
// corrupt or hostile file can neither make us read out of bounds nor allocate more than the file
// could describe: every array is bounded by the size of the data section it lives in.

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>
#include <type_traits>
#include <utility>

#include "anima/core/checksum.h"
#include "anima/core/file.h"
#include "anima/io/io.h"

namespace anima::io {
namespace {

// Arrays are memcpy'd between the file and the data model, which is only right on a
// little-endian host with tightly packed GLM types (glm::quat in x, y, z, w order).
static_assert(std::endian::native == std::endian::little, ".anima loading assumes a little-endian host");
static_assert(sizeof(vec2) == 8 && sizeof(vec3) == 12 && sizeof(vec4) == 16 && sizeof(quat) == 16 &&
              sizeof(mat4) == 64);
static_assert(offsetof(quat, x) == 0 && offsetof(quat, w) == 12);
static_assert(std::is_trivially_copyable_v<vec3> && std::is_trivially_copyable_v<quat> &&
              std::is_trivially_copyable_v<mat4>);

using u8 = std::uint8_t;
using u32 = std::uint32_t;
using u64 = std::uint64_t;

constexpr u8 kMagic[8] = {'A', 'N', 'I', 'M', 'A', 0, '\r', '\n'};
constexpr u32 kVersion = 1;
// Header flag 1: bytes [36, 40) hold f32 unit_m (metres per file unit); without it the unit is 1 m.
constexpr u32 kFlagUnit = 1;
constexpr std::size_t kUnitOffset = 36;
constexpr u32 kEndianMarker = 0x01020304u;
constexpr std::size_t kHeaderSize = 48;
constexpr std::size_t kHeaderCrcOffset = 32;
constexpr std::size_t kEntrySize = 32;
constexpr std::size_t kAlign = 16;

enum Section : u32 {
  kStrings = 0,
  kData,
  kJoints,
  kMeshes,
  kSubmeshes,
  kMorphTargets,
  kClips,
  kJointTracks,
  kMorphTracks,
  kMaterials,
  kImages,
  kSectionCount
};

struct SectionInfo {
  const char* name;
  std::size_t record_size;  // 1 for the byte sections (strings, data)
};

// Index = Section; the type stored in the file is index + 1.
constexpr std::array<SectionInfo, kSectionCount> kSectionInfo = {{
    {"strings", 1},
    {"data", 1},
    {"joints", 56},
    {"meshes", 192},
    {"submeshes", 16},
    {"morph_targets", 64},
    {"clips", 32},
    {"joint_tracks", 120},
    {"morph_tracks", 48},
    {"materials", 64},
    {"images", 32},
}};

constexpr u64 align_up(u64 x) { return (x + (kAlign - 1)) & ~static_cast<u64>(kAlign - 1); }

// ---------------------------------------------------------------------------------------------
// Writing

class Writer {
 public:
  std::array<std::vector<u8>, kSectionCount> sections;
  std::array<u32, kSectionCount> counts{};

  template <class T>
  static void put(std::vector<u8>& out, T value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::size_t at = out.size();
    out.resize(at + sizeof(T));
    std::memcpy(out.data() + at, &value, sizeof(T));
  }
  static void put_u32(std::vector<u8>& out, u32 v) { put(out, v); }
  static void put_i32(std::vector<u8>& out, std::int32_t v) { put(out, v); }
  static void put_f32(std::vector<u8>& out, float v) { put(out, v); }
  static void put_u64(std::vector<u8>& out, u64 v) { put(out, v); }

  void put_string(std::vector<u8>& rec, const std::string& s) {
    std::vector<u8>& table = sections[kStrings];
    put_u32(rec, static_cast<u32>(table.size()));
    put_u32(rec, static_cast<u32>(s.size()));
    table.insert(table.end(), s.begin(), s.end());
  }

  // The data section is not built here: arrays are remembered as (offset, bytes) chunks and
  // copied once, straight from the asset into the output, by serialize_anima.
  struct Chunk {
    u64 offset;
    const void* bytes;
    std::size_t size;
  };
  std::vector<Chunk> data_chunks;
  u64 data_size = 0;

  template <class T>
  void put_array(std::vector<u8>& rec, const std::vector<T>& values) {
    static_assert(std::is_trivially_copyable_v<T>);
    data_size = align_up(data_size);
    put_u64(rec, data_size);
    put_u64(rec, values.size());
    if (!values.empty()) data_chunks.push_back({data_size, values.data(), values.size() * sizeof(T)});
    data_size += values.size() * sizeof(T);
  }

  // Appends a finished record and checks it has the size docs/FORMAT.md gives.
  void add(Section s, const std::vector<u8>& rec) {
    assert(rec.size() == kSectionInfo[s].record_size);
    sections[s].insert(sections[s].end(), rec.begin(), rec.end());
    ++counts[s];
  }

  template <class V>
  void put_channel(std::vector<u8>& rec, const Keyframes<V>& k) {
    put_u32(rec, static_cast<u32>(k.interpolation));
    put_u32(rec, 0);
    put_array(rec, k.times);
    put_array(rec, k.values);
  }
};

// ---------------------------------------------------------------------------------------------
// Reading

struct SectionView {
  u64 offset = 0;
  u64 size = 0;
  u64 count = 0;
  std::size_t entry = 0;  // index in the section table
  bool present = false;
};

// Reads consecutive little-endian fields of one record. The caller has checked that the whole
// record lies inside the file; at() is the absolute file offset of the next field, for errors.
class RecordReader {
 public:
  RecordReader(std::span<const u8> bytes, u64 offset) : bytes_(bytes), pos_(offset) {}

  template <class T>
  T get() {
    assert(pos_ + sizeof(T) <= bytes_.size());
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  u32 u32_() { return get<u32>(); }
  std::int32_t i32() { return get<std::int32_t>(); }
  float f32() { return get<float>(); }
  u64 u64_() { return get<u64>(); }
  u64 at() const { return pos_; }

 private:
  std::span<const u8> bytes_;
  u64 pos_;
};

class Parser {
 public:
  Parser(std::span<const u8> bytes, std::string name) : bytes_(bytes), name_(std::move(name)) {}

  Result<Asset> run() {
    ANIMA_CHECK(read_header_and_table());
    Asset asset;
    asset.source = name_;
    asset.unit_m = unit_m_;
    ANIMA_CHECK(read_skeleton(asset));
    ANIMA_CHECK(read_images(asset));
    ANIMA_CHECK(read_materials(asset));
    ANIMA_CHECK(read_meshes(asset));
    ANIMA_CHECK(read_clips(asset));
    if (auto s = asset.validate(); !s) return s.error().in_file(name_);
    return asset;
  }

 private:
  std::span<const u8> bytes_;
  std::string name_;
  std::array<SectionView, kSectionCount> sec_{};
  float unit_m_ = 1.0f;

  Error fail(std::string where, std::string what) const {
    return make_error(std::move(what), std::move(where), name_);
  }
  Error fail_at(Section s, u64 byte, std::string what) const {
    return fail(std::string("section '") + kSectionInfo[s].name + "' byte " + std::to_string(byte), std::move(what));
  }

  u32 header_u32(std::size_t at) const {
    u32 v;
    std::memcpy(&v, bytes_.data() + at, 4);
    return v;
  }
  u64 header_u64(std::size_t at) const {
    u64 v;
    std::memcpy(&v, bytes_.data() + at, 8);
    return v;
  }

  Status read_header_and_table() {
    const u64 n = bytes_.size();
    if (n == 0) return fail({}, "file is empty, not an .anima file");
    if (n < kHeaderSize)
      return fail("header", "file is " + std::to_string(n) + " bytes, too short for the " +
                                std::to_string(kHeaderSize) + "-byte .anima header");
    if (std::memcmp(bytes_.data(), kMagic, sizeof kMagic) != 0)
      return fail("byte 0", "not an .anima file (the first 8 bytes are not the \"ANIMA\\0\\r\\n\" magic)");
    // The version comes before anything else: a newer version may lay the rest out differently.
    const u32 version = header_u32(8);
    if (version > kVersion)
      return fail("byte 8", "written by a newer anima (version " + std::to_string(version) + "), this one reads " +
                                std::to_string(kVersion));
    if (version == 0) return fail("byte 8", "version 0 is not a valid .anima version");
    const u32 marker = header_u32(12);
    if (marker == 0x04030201u)
      return fail("byte 12", "the file is big-endian; .anima files are little-endian");
    if (marker != kEndianMarker) return fail("byte 12", "bad endianness marker (corrupt header)");

    const u32 section_count = header_u32(16);
    if (section_count != kSectionCount)
      return fail("byte 16", "header lists " + std::to_string(section_count) + " sections, version 1 files have " +
                                 std::to_string(kSectionCount));
    const u64 table_end = kHeaderSize + u64{kSectionCount} * kEntrySize;
    const u64 file_size = header_u64(24);
    if (file_size != n) {
      if (file_size > n)
        return fail("byte 24", "file is truncated: the header says " + std::to_string(file_size) + " bytes, only " +
                                   std::to_string(n) + " are present");
      return fail("byte 24", "the header says the file has " + std::to_string(file_size) + " bytes, it has " +
                                 std::to_string(n) + " (trailing data or corrupt header)");
    }
    if (n < table_end)
      return fail("section table", "file is " + std::to_string(n) + " bytes, too short for its section table (" +
                                       std::to_string(table_end) + " bytes)");
    // Header CRC: bytes [0, 32) and [36, table_end), i.e. header and table without the CRC field.
    const u32 stored_crc = header_u32(kHeaderCrcOffset);
    u32 crc = crc32(bytes_.subspan(0, kHeaderCrcOffset));
    crc = crc32(bytes_.subspan(kHeaderCrcOffset + 4, table_end - kHeaderCrcOffset - 4), crc);
    if (crc != stored_crc)
      return fail("byte 32", "header/section table CRC mismatch (corrupt file)");
    const u32 flags = header_u32(20);
    if ((flags & ~kFlagUnit) != 0)
      return fail("byte 20", "unknown flags " + std::to_string(flags & ~kFlagUnit) + " (version 1 defines only " +
                                 std::to_string(kFlagUnit) + ": unit)");
    std::size_t reserved_from = kUnitOffset;
    if (flags & kFlagUnit) {
      float unit = 0.0f;
      std::memcpy(&unit, bytes_.data() + kUnitOffset, 4);
      if (!std::isfinite(unit) || !(unit > 0.0f))
        return fail("byte " + std::to_string(kUnitOffset), "unit (metres per file unit) is not a finite number > 0");
      unit_m_ = unit;
      reserved_from = kUnitOffset + 4;
    }
    for (std::size_t b = reserved_from; b < kHeaderSize; ++b)
      if (bytes_[b] != 0) return fail("byte " + std::to_string(b), "reserved header byte is not zero");

    std::array<std::size_t, kSectionCount> order{};
    for (std::size_t i = 0; i < kSectionCount; ++i) {
      const std::size_t e = kHeaderSize + i * kEntrySize;
      const std::string where = "section table entry " + std::to_string(i) + " (byte " + std::to_string(e) + ")";
      const u32 type = header_u32(e);
      if (type == 0 || type > kSectionCount)
        return fail(where, "unknown section type " + std::to_string(type));
      SectionView& s = sec_[type - 1];
      const char* sname = kSectionInfo[type - 1].name;
      if (s.present) return fail(where, std::string("section '") + sname + "' appears twice");
      s.present = true;
      s.entry = i;
      s.count = header_u32(e + 4);
      s.offset = header_u64(e + 8);
      s.size = header_u64(e + 16);
      if (header_u32(e + 28) != 0) return fail(where, "reserved field is not zero");
      if (s.offset % kAlign != 0)
        return fail(where, std::string("section '") + sname + "' offset " + std::to_string(s.offset) +
                               " is not 16-byte aligned");
      if (s.offset < table_end || s.offset > n || s.size > n - s.offset)
        return fail(where, std::string("section '") + sname + "' (offset " + std::to_string(s.offset) + ", " +
                               std::to_string(s.size) + " bytes) lies outside the file's payload (bytes " +
                               std::to_string(table_end) + ".." + std::to_string(n) + ")");
      const std::size_t rec = kSectionInfo[type - 1].record_size;
      if (s.size % rec != 0 || s.size / rec != s.count)
        return fail(where, std::string("section '") + sname + "' has " + std::to_string(s.size) + " bytes for " +
                               std::to_string(s.count) + " records of " + std::to_string(rec) + " bytes");
      order[i] = type - 1;
    }
    // Sections may come in any order but must not overlap; every byte between them is padding
    // and must be zero (padding lies outside the section CRCs, so this is what protects it).
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return std::pair(sec_[a].offset, sec_[a].size) < std::pair(sec_[b].offset, sec_[b].size);
    });
    u64 cursor = table_end;
    auto check_zero = [&](u64 from, u64 to) -> Status {
      for (u64 b = from; b < to; ++b)
        if (bytes_[b] != 0) return fail("byte " + std::to_string(b), "padding byte between sections is not zero");
      return ok();
    };
    for (std::size_t s : order) {
      if (sec_[s].offset < cursor)
        return fail(std::string("section '") + kSectionInfo[s].name + "' byte " + std::to_string(sec_[s].offset),
                    "section overlaps the one before it (ends at byte " + std::to_string(cursor) + ")");
      ANIMA_CHECK(check_zero(cursor, sec_[s].offset));
      cursor = sec_[s].offset + sec_[s].size;
    }
    ANIMA_CHECK(check_zero(cursor, n));
    for (std::size_t i = 0; i < kSectionCount; ++i) {
      const SectionView& s = sec_[i];
      const u32 stored = header_u32(kHeaderSize + s.entry * kEntrySize + 24);
      if (crc32(bytes_.subspan(s.offset, s.size)) != stored)
        return fail_at(static_cast<Section>(i), s.offset,
                       "CRC mismatch over " + std::to_string(s.size) + " bytes (corrupt file)");
    }
    return ok();
  }

  u64 record_offset(Section s, u64 index) const { return sec_[s].offset + index * kSectionInfo[s].record_size; }

  Result<std::string> read_string(RecordReader& r, Section s) const {
    const u64 at = r.at();
    const u64 off = r.u32_();
    const u64 len = r.u32_();
    const u64 size = sec_[kStrings].size;
    if (off > size || len > size - off)
      return fail_at(s, at, "string (offset " + std::to_string(off) + ", " + std::to_string(len) +
                                " bytes) lies outside the string table (" + std::to_string(size) + " bytes)");
    const char* p = reinterpret_cast<const char*>(bytes_.data() + sec_[kStrings].offset + off);
    return std::string(p, len);
  }

  template <class T>
  Result<std::vector<T>> read_array(RecordReader& r, Section s, const char* what) const {
    const u64 at = r.at();
    const u64 off = r.u64_();
    const u64 count = r.u64_();
    const u64 size = sec_[kData].size;
    if (off % kAlign != 0)
      return fail_at(s, at, std::string("array '") + what + "' offset " + std::to_string(off) +
                                " is not 16-byte aligned");
    if (off > size || count > (size - off) / sizeof(T))
      return fail_at(s, at, std::string("array '") + what + "' (" + std::to_string(count) + " elements of " +
                                std::to_string(sizeof(T)) + " bytes at offset " + std::to_string(off) +
                                ") exceeds the data section (" + std::to_string(size) + " bytes)");
    std::vector<T> v(static_cast<std::size_t>(count));
    if (count > 0) std::memcpy(static_cast<void*>(v.data()), bytes_.data() + sec_[kData].offset + off, count * sizeof(T));
    return v;
  }

  Result<Interpolation> read_interpolation(RecordReader& r, Section s) const {
    const u64 at = r.at();
    const u32 v = r.u32_();
    if (v > static_cast<u32>(Interpolation::kCubicSpline))
      return fail_at(s, at, "unknown interpolation " + std::to_string(v));
    return static_cast<Interpolation>(v);
  }

  Status expect_zero(RecordReader& r, Section s) const {
    const u64 at = r.at();
    if (r.u32_() != 0) return fail_at(s, at, "reserved field is not zero");
    return ok();
  }

  // Records of `child` are owned by consecutive parents: parent k owns [first, first + count),
  // starting where parent k-1 stopped, and together they own every record exactly once.
  Status check_range(Section parent, u64 at, Section child, u64 first, u64 count, u64& next) const {
    if (first != next || count > sec_[child].count - std::min(first, sec_[child].count))
      return fail_at(parent, at, std::string("range ") + std::to_string(first) + "+" + std::to_string(count) +
                                     " of '" + kSectionInfo[child].name + "' is not the next " +
                                     std::to_string(count) + " of its " + std::to_string(sec_[child].count) +
                                     " records (expected to start at " + std::to_string(next) + ")");
    next = first + count;
    return ok();
  }
  Status check_all_used(Section parent, Section child, u64 next) const {
    if (next != sec_[child].count)
      return fail_at(parent, sec_[parent].offset, std::to_string(sec_[child].count - next) + " '" +
                                                     kSectionInfo[child].name + "' records belong to nothing");
    return ok();
  }

  Status read_skeleton(Asset& asset) const {
    const u64 n = sec_[kJoints].count;
    std::vector<std::string> names;
    std::vector<int> parents;
    std::vector<Transform> rest;
    names.reserve(n);
    parents.reserve(n);
    rest.reserve(n);
    for (u64 j = 0; j < n; ++j) {
      RecordReader r(bytes_, record_offset(kJoints, j));
      ANIMA_TRY(std::string name, read_string(r, kJoints));
      names.push_back(std::move(name));
      parents.push_back(r.i32());
      ANIMA_CHECK(expect_zero(r, kJoints));
      Transform t;
      for (int i = 0; i < 3; ++i) t.translation[i] = r.f32();
      t.rotation.x = r.f32();
      t.rotation.y = r.f32();
      t.rotation.z = r.f32();
      t.rotation.w = r.f32();
      for (int i = 0; i < 3; ++i) t.scale[i] = r.f32();
      rest.push_back(t);
    }
    auto skeleton = Skeleton::create(std::move(names), std::move(parents), std::move(rest));
    if (!skeleton) {
      Error e = skeleton.error().in_file(name_);
      e.where = "section 'joints'" + (e.where.empty() ? std::string() : ", " + e.where);
      return e;
    }
    asset.skeleton = std::move(skeleton).value();
    return ok();
  }

  Status read_images(Asset& asset) const {
    for (u64 i = 0; i < sec_[kImages].count; ++i) {
      RecordReader r(bytes_, record_offset(kImages, i));
      Image im;
      ANIMA_TRY(im.name, read_string(r, kImages));
      const u64 at = r.at();
      im.width = r.i32();
      im.height = r.i32();
      if (im.width < 0 || im.height < 0)
        return fail_at(kImages, at, "image '" + im.name + "' has a negative size");
      ANIMA_TRY(im.rgba8, read_array<u8>(r, kImages, "rgba8"));
      if (im.rgba8.size() != u64(im.width) * u64(im.height) * 4)
        return fail_at(kImages, at, "image '" + im.name + "' is " + std::to_string(im.width) + "x" +
                                        std::to_string(im.height) + " but has " + std::to_string(im.rgba8.size()) +
                                        " bytes of RGBA8 pixels");
      asset.images.push_back(std::move(im));
    }
    return ok();
  }

  Status read_materials(Asset& asset) const {
    for (u64 i = 0; i < sec_[kMaterials].count; ++i) {
      RecordReader r(bytes_, record_offset(kMaterials, i));
      Material m;
      ANIMA_TRY(m.name, read_string(r, kMaterials));
      for (int c = 0; c < 4; ++c) m.base_color[c] = r.f32();
      m.metallic = r.f32();
      m.roughness = r.f32();
      for (int c = 0; c < 3; ++c) m.specular[c] = r.f32();
      const u64 at = r.at();
      const u32 double_sided = r.u32_();
      if (double_sided > 1) return fail_at(kMaterials, at, "double_sided is " + std::to_string(double_sided) + ", not 0 or 1");
      m.double_sided = double_sided == 1;
      for (int* img : {&m.base_color_image, &m.normal_image, &m.metallic_roughness_image, &m.specular_image}) {
        const u64 img_at = r.at();
        *img = r.i32();
        if (*img < -1) return fail_at(kMaterials, img_at, "image index " + std::to_string(*img) + " (use -1 for none)");
      }
      asset.materials.push_back(std::move(m));
    }
    return ok();
  }

  Status read_meshes(Asset& asset) const {
    u64 next_submesh = 0, next_target = 0;
    for (u64 i = 0; i < sec_[kMeshes].count; ++i) {
      RecordReader r(bytes_, record_offset(kMeshes, i));
      SkinnedMesh m;
      ANIMA_TRY(m.name, read_string(r, kMeshes));
      const u64 infl_at = r.at();
      m.influences_per_vertex = r.u32_();
      if (m.influences_per_vertex > SkinnedMesh::kMaxInfluences)
        return fail_at(kMeshes, infl_at, std::to_string(m.influences_per_vertex) + " influences per vertex, at most " +
                                             std::to_string(SkinnedMesh::kMaxInfluences));
      ANIMA_CHECK(expect_zero(r, kMeshes));
      ANIMA_TRY(m.positions, read_array<vec3>(r, kMeshes, "positions"));
      ANIMA_TRY(m.normals, read_array<vec3>(r, kMeshes, "normals"));
      ANIMA_TRY(m.tangents, read_array<vec4>(r, kMeshes, "tangents"));
      ANIMA_TRY(m.uvs, read_array<vec2>(r, kMeshes, "uvs"));
      ANIMA_TRY(m.colors, read_array<vec4>(r, kMeshes, "colors"));
      ANIMA_TRY(m.joints, read_array<std::uint16_t>(r, kMeshes, "joints"));
      ANIMA_TRY(m.weights, read_array<float>(r, kMeshes, "weights"));
      ANIMA_TRY(m.inverse_bind, read_array<mat4>(r, kMeshes, "inverse_bind"));
      ANIMA_TRY(m.indices, read_array<u32>(r, kMeshes, "indices"));
      ANIMA_TRY(m.default_morph_weights, read_array<float>(r, kMeshes, "default_morph_weights"));
      u64 at = r.at();
      const u64 first_submesh = r.u32_(), submesh_count = r.u32_();
      ANIMA_CHECK(check_range(kMeshes, at, kSubmeshes, first_submesh, submesh_count, next_submesh));
      at = r.at();
      const u64 first_target = r.u32_(), target_count = r.u32_();
      ANIMA_CHECK(check_range(kMeshes, at, kMorphTargets, first_target, target_count, next_target));
      for (u64 k = first_submesh; k < first_submesh + submesh_count; ++k) {
        RecordReader s(bytes_, record_offset(kSubmeshes, k));
        Submesh sm;
        sm.first_index = s.u32_();
        sm.index_count = s.u32_();
        const u64 mat_at = s.at();
        sm.material = s.i32();
        if (sm.material < -1)
          return fail_at(kSubmeshes, mat_at, "material index " + std::to_string(sm.material) + " (use -1 for none)");
        ANIMA_CHECK(expect_zero(s, kSubmeshes));
        m.submeshes.push_back(sm);
      }
      for (u64 k = first_target; k < first_target + target_count; ++k) {
        RecordReader t(bytes_, record_offset(kMorphTargets, k));
        MorphTarget mt;
        ANIMA_TRY(mt.name, read_string(t, kMorphTargets));
        ANIMA_TRY(mt.position_deltas, read_array<vec3>(t, kMorphTargets, "position_deltas"));
        ANIMA_TRY(mt.normal_deltas, read_array<vec3>(t, kMorphTargets, "normal_deltas"));
        ANIMA_TRY(mt.tangent_deltas, read_array<vec3>(t, kMorphTargets, "tangent_deltas"));
        ANIMA_CHECK(expect_zero(t, kMorphTargets));
        ANIMA_CHECK(expect_zero(t, kMorphTargets));
        m.morph_targets.push_back(std::move(mt));
      }
      asset.meshes.push_back(std::move(m));
    }
    ANIMA_CHECK(check_all_used(kMeshes, kSubmeshes, next_submesh));
    return check_all_used(kMeshes, kMorphTargets, next_target);
  }

  template <class V>
  Status read_channel(RecordReader& r, Keyframes<V>& k, const char* what) const {
    const u64 at = r.at();
    ANIMA_TRY(k.interpolation, read_interpolation(r, kJointTracks));
    ANIMA_CHECK(expect_zero(r, kJointTracks));
    ANIMA_TRY(k.times, read_array<float>(r, kJointTracks, "times"));
    ANIMA_TRY(k.values, read_array<V>(r, kJointTracks, "values"));
    if (k.values.size() != k.times.size() * k.values_per_key())
      return fail_at(kJointTracks, at, std::string(what) + " channel has " + std::to_string(k.values.size()) +
                                           " values for " + std::to_string(k.times.size()) + " " +
                                           to_string(k.interpolation) + " keys");
    return ok();
  }

  Status read_clips(Asset& asset) const {
    u64 next_track = 0, next_morph = 0;
    for (u64 i = 0; i < sec_[kClips].count; ++i) {
      RecordReader r(bytes_, record_offset(kClips, i));
      Clip c;
      ANIMA_TRY(c.name, read_string(r, kClips));
      c.duration_s = r.f32();
      ANIMA_CHECK(expect_zero(r, kClips));
      u64 at = r.at();
      const u64 first_track = r.u32_(), track_count = r.u32_();
      ANIMA_CHECK(check_range(kClips, at, kJointTracks, first_track, track_count, next_track));
      at = r.at();
      const u64 first_morph = r.u32_(), morph_count = r.u32_();
      ANIMA_CHECK(check_range(kClips, at, kMorphTracks, first_morph, morph_count, next_morph));
      c.joints.resize(track_count);
      for (u64 k = 0; k < track_count; ++k) {
        RecordReader t(bytes_, record_offset(kJointTracks, first_track + k));
        ANIMA_CHECK(read_channel(t, c.joints[k].translation, "translation"));
        ANIMA_CHECK(read_channel(t, c.joints[k].rotation, "rotation"));
        ANIMA_CHECK(read_channel(t, c.joints[k].scale, "scale"));
      }
      for (u64 k = first_morph; k < first_morph + morph_count; ++k) {
        RecordReader t(bytes_, record_offset(kMorphTracks, k));
        MorphWeightTrack w;
        w.mesh = t.u32_();
        w.target_count = t.u32_();
        ANIMA_TRY(w.interpolation, read_interpolation(t, kMorphTracks));
        ANIMA_CHECK(expect_zero(t, kMorphTracks));
        ANIMA_TRY(w.times, read_array<float>(t, kMorphTracks, "times"));
        ANIMA_TRY(w.values, read_array<float>(t, kMorphTracks, "values"));
        c.morph_weights.push_back(std::move(w));
      }
      asset.clips.push_back(std::move(c));
    }
    ANIMA_CHECK(check_all_used(kClips, kJointTracks, next_track));
    return check_all_used(kClips, kMorphTracks, next_morph);
  }
};

}  // namespace

std::vector<std::uint8_t> serialize_anima(const Asset& asset) {
  Writer w;
  using W = Writer;
  const Skeleton& sk = asset.skeleton;
  for (std::size_t j = 0; j < sk.joint_count(); ++j) {
    std::vector<u8> rec;
    const Transform& t = sk.rest_pose()[j];
    w.put_string(rec, sk.name(j));
    W::put_i32(rec, sk.parent(j));
    W::put_u32(rec, 0);
    for (int i = 0; i < 3; ++i) W::put_f32(rec, t.translation[i]);
    for (float f : {t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w}) W::put_f32(rec, f);
    for (int i = 0; i < 3; ++i) W::put_f32(rec, t.scale[i]);
    w.add(kJoints, rec);
  }
  for (const Image& im : asset.images) {
    std::vector<u8> rec;
    w.put_string(rec, im.name);
    W::put_i32(rec, im.width);
    W::put_i32(rec, im.height);
    w.put_array(rec, im.rgba8);
    w.add(kImages, rec);
  }
  for (const Material& m : asset.materials) {
    std::vector<u8> rec;
    w.put_string(rec, m.name);
    for (int c = 0; c < 4; ++c) W::put_f32(rec, m.base_color[c]);
    W::put_f32(rec, m.metallic);
    W::put_f32(rec, m.roughness);
    for (int c = 0; c < 3; ++c) W::put_f32(rec, m.specular[c]);
    W::put_u32(rec, m.double_sided ? 1 : 0);
    for (int img : {m.base_color_image, m.normal_image, m.metallic_roughness_image, m.specular_image})
      W::put_i32(rec, img);
    w.add(kMaterials, rec);
  }
  for (const SkinnedMesh& m : asset.meshes) {
    std::vector<u8> rec;
    w.put_string(rec, m.name);
    W::put_u32(rec, m.influences_per_vertex);
    W::put_u32(rec, 0);
    w.put_array(rec, m.positions);
    w.put_array(rec, m.normals);
    w.put_array(rec, m.tangents);
    w.put_array(rec, m.uvs);
    w.put_array(rec, m.colors);
    w.put_array(rec, m.joints);
    w.put_array(rec, m.weights);
    w.put_array(rec, m.inverse_bind);
    w.put_array(rec, m.indices);
    w.put_array(rec, m.default_morph_weights);
    W::put_u32(rec, w.counts[kSubmeshes]);
    W::put_u32(rec, static_cast<u32>(m.submeshes.size()));
    W::put_u32(rec, w.counts[kMorphTargets]);
    W::put_u32(rec, static_cast<u32>(m.morph_targets.size()));
    w.add(kMeshes, rec);
    for (const Submesh& s : m.submeshes) {
      std::vector<u8> sr;
      W::put_u32(sr, s.first_index);
      W::put_u32(sr, s.index_count);
      W::put_i32(sr, s.material);
      W::put_u32(sr, 0);
      w.add(kSubmeshes, sr);
    }
    for (const MorphTarget& t : m.morph_targets) {
      std::vector<u8> tr;
      w.put_string(tr, t.name);
      w.put_array(tr, t.position_deltas);
      w.put_array(tr, t.normal_deltas);
      w.put_array(tr, t.tangent_deltas);
      W::put_u64(tr, 0);
      w.add(kMorphTargets, tr);
    }
  }
  for (const Clip& c : asset.clips) {
    std::vector<u8> rec;
    w.put_string(rec, c.name);
    W::put_f32(rec, c.duration_s);
    W::put_u32(rec, 0);
    W::put_u32(rec, w.counts[kJointTracks]);
    W::put_u32(rec, static_cast<u32>(c.joints.size()));
    W::put_u32(rec, w.counts[kMorphTracks]);
    W::put_u32(rec, static_cast<u32>(c.morph_weights.size()));
    w.add(kClips, rec);
    for (const JointTrack& t : c.joints) {
      std::vector<u8> tr;
      w.put_channel(tr, t.translation);
      w.put_channel(tr, t.rotation);
      w.put_channel(tr, t.scale);
      w.add(kJointTracks, tr);
    }
    for (const MorphWeightTrack& mw : c.morph_weights) {
      std::vector<u8> tr;
      W::put_u32(tr, mw.mesh);
      W::put_u32(tr, mw.target_count);
      W::put_u32(tr, static_cast<u32>(mw.interpolation));
      W::put_u32(tr, 0);
      w.put_array(tr, mw.times);
      w.put_array(tr, mw.values);
      w.add(kMorphTracks, tr);
    }
  }
  w.counts[kStrings] = static_cast<u32>(w.sections[kStrings].size());
  w.counts[kData] = static_cast<u32>(std::min<u64>(w.data_size, 0xFFFFFFFFu));

  // Layout: header, table, then the sections in Section order, each 16-byte aligned.
  const u64 table_end = kHeaderSize + u64{kSectionCount} * kEntrySize;
  std::array<u64, kSectionCount> offsets{};
  u64 end = table_end;
  auto section_size = [&](std::size_t s) -> u64 { return s == kData ? w.data_size : w.sections[s].size(); };
  for (std::size_t s = 0; s < kSectionCount; ++s) {
    offsets[s] = align_up(end);
    end = offsets[s] + section_size(s);
  }
  const u64 file_size = align_up(end);
  std::vector<u8> out(file_size, 0);
  std::memcpy(out.data(), kMagic, sizeof kMagic);
  auto put32 = [&](std::size_t at, u32 v) { std::memcpy(out.data() + at, &v, 4); };
  auto put64 = [&](std::size_t at, u64 v) { std::memcpy(out.data() + at, &v, 8); };
  put32(8, kVersion);
  put32(12, kEndianMarker);
  put32(16, kSectionCount);
  // Metres are the default: such files keep flags 0 and stay byte-identical to older writers'.
  if (asset.unit_m != 1.0f) {
    put32(20, kFlagUnit);
    std::memcpy(out.data() + kUnitOffset, &asset.unit_m, 4);
  } else {
    put32(20, 0);
  }
  put64(24, file_size);
  for (std::size_t s = 0; s < kSectionCount; ++s) {
    const std::size_t e = kHeaderSize + s * kEntrySize;
    if (s == kData) {
      for (const Writer::Chunk& c : w.data_chunks) std::memcpy(out.data() + offsets[s] + c.offset, c.bytes, c.size);
    } else if (!w.sections[s].empty()) {
      std::memcpy(out.data() + offsets[s], w.sections[s].data(), w.sections[s].size());
    }
    put32(e, static_cast<u32>(s + 1));
    // A data or string section over 4 GiB would overflow the u32 count; the reader checks
    // count == size, so such a file is refused, never misread.
    put32(e + 4, s == kStrings ? static_cast<u32>(std::min<u64>(w.sections[s].size(), 0xFFFFFFFFu)) : w.counts[s]);
    put64(e + 8, offsets[s]);
    put64(e + 16, section_size(s));
    put32(e + 24, crc32(std::span<const u8>(out).subspan(offsets[s], section_size(s))));
  }
  const std::span<const u8> all(out);
  u32 crc = crc32(all.subspan(0, kHeaderCrcOffset));
  crc = crc32(all.subspan(kHeaderCrcOffset + 4, table_end - kHeaderCrcOffset - 4), crc);
  put32(kHeaderCrcOffset, crc);
  return out;
}

Result<Asset> parse_anima(std::span<const std::uint8_t> bytes, const std::string& name) {
  return Parser(bytes, name).run();
}

Result<Asset> load_anima(const std::filesystem::path& path) {
  // Mapped rather than read: the arrays are copied once, from the page cache into the asset.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return make_error("is a directory, not a file", {}, path.string());
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return make_error("no such file", {}, path.string());
    return make_error(std::string("cannot open: ") + std::strerror(errno), {}, path.string());
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return make_error("not a regular file", {}, path.string());
  }
  const std::size_t size = static_cast<std::size_t>(st.st_size);
  if (size == 0) {
    ::close(fd);
    return parse_anima({}, path.string());
  }
  void* map = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (map == MAP_FAILED) {
    // Some file systems cannot map: fall back to reading.
    ANIMA_TRY(std::vector<std::uint8_t> bytes, read_file(path));
    return parse_anima(bytes, path.string());
  }
  auto asset = parse_anima(std::span(static_cast<const std::uint8_t*>(map), size), path.string());
  ::munmap(map, size);
  return asset;
}

Status save_anima(const Asset& asset, const std::filesystem::path& path) {
  // Refusing here beats writing a file that load_anima would then reject.
  if (auto s = asset.validate(); !s) return s.error().in_file(path.string());
  return write_file_atomic(path, serialize_anima(asset));
}

}  // namespace anima::io
