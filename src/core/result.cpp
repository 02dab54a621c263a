#include "anima/core/result.h"

namespace anima {

std::string Error::message() const {
  std::string out;
  for (const std::string* part : {&file, &where, &what}) {
    if (part->empty()) continue;
    if (!out.empty()) out += ": ";
    out += *part;
  }
  return out.empty() ? std::string("unknown error") : out;
}

Error Error::in_file(std::string path) const {
  Error e = *this;
  if (e.file.empty()) e.file = std::move(path);
  return e;
}

Error make_error(std::string what, std::string where, std::string file) {
  return Error{std::move(file), std::move(where), std::move(what)};
}

}  // namespace anima
