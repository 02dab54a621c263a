// being written
#include "anima/io/io.h"
namespace anima::io {
Result<Asset> load_anima(const std::filesystem::path& path) { return make_error(".anima is being written", {}, path.string()); }
Result<Asset> parse_anima(std::span<const std::uint8_t>, const std::string& name) { return make_error(".anima is being written", {}, name); }
std::vector<std::uint8_t> serialize_anima(const Asset&) { return {}; }
Status save_anima(const Asset&, const std::filesystem::path& path) { return make_error(".anima is being written", {}, path.string()); }
}
