// being written
#include "anima/io/io.h"
namespace anima::io {
Result<Asset> load_gltf(const std::filesystem::path& path, ImportReport*) { return make_error("glTF import is being written", {}, path.string()); }
}
