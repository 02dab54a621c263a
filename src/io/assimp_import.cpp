// being written
#include "anima/io/io.h"
namespace anima::io {
Result<Asset> load_assimp(const std::filesystem::path& path, ImportReport*) { return make_error("Assimp import is being written", {}, path.string()); }
}
