#include "anima/io/png.h"

#include "anima/core/file.h"

// stb's implementation is compiled here with internal linkage, so it cannot clash with another
// copy (tinygltf, libstb) elsewhere in the program.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#define STBI_WRITE_NO_STDIO
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb_image_write.h>
#pragma GCC diagnostic pop

namespace anima::io {
namespace {
void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(context);
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  out->insert(out->end(), bytes, bytes + size);
}
}  // namespace

Result<std::vector<std::uint8_t>> encode_png(const Image& image) {
  const std::string where = "image '" + image.name + "'";
  if (image.width < 1 || image.height < 1)
    return make_error("image is empty (" + std::to_string(image.width) + "x" + std::to_string(image.height) + ")", where);
  if (image.rgba8.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 4)
    return make_error("image has " + std::to_string(image.rgba8.size()) + " bytes for " + std::to_string(image.width) +
                          "x" + std::to_string(image.height) + " RGBA8",
                      where);
  std::vector<std::uint8_t> png;
  if (!stbi_write_png_to_func(append_bytes, &png, image.width, image.height, 4, image.rgba8.data(), image.width * 4))
    return make_error("PNG encoding failed", where);
  return png;
}

Status write_png(const Image& image, const std::filesystem::path& path) {
  auto png = encode_png(image);
  if (!png) return png.error().in_file(path.string());
  return write_file_atomic(path, *png);
}

}  // namespace anima::io
