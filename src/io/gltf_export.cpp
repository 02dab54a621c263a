// being written
#include "anima/io/io.h"
namespace anima::io {
Result<std::vector<std::uint8_t>> serialize_glb(const Asset&) { return make_error("glb export is being written"); }
Status save_glb(const Asset&, const std::filesystem::path& path) { return make_error("glb export is being written", {}, path.string()); }
}
