// Character files: JSON -> Course, errors by JSON path.
#include "anima/character/character_json.h"

#include <nlohmann/json.hpp>

#include "anima/core/file.h"
#include "anima/graph/detail/json_reader.h"

namespace anima::character {

namespace {

using json = nlohmann::json;
using json_detail::Node;
using json_detail::Reader;

bool read_course(Reader& r, const Node& top, Course& out) {
  if (!r.object(top, {"samples"})) return false;
  if (!top.has("samples")) return r.fail(top, "missing \"samples\"");
  const Node list = top.at("samples");
  if (!r.array(list)) return false;
  for (std::size_t i = 0; i < list.j.size(); ++i) {
    const Node n = list.at(i);
    CourseSample s;
    if (!r.object(n, {"t", "stick", "jump"})) return false;
    if (!n.has("t")) return r.fail(n, "missing \"t\"");
    if (!r.number(n, "t", s.t) || !r.boolean(n, "jump", s.jump)) return false;
    if (n.has("stick")) {
      const Node st = n.at("stick");
      if (!st.j.is_array() || st.j.size() != 2 || !st.j[0].is_number() || !st.j[1].is_number())
        return r.fail(st, "expected [x, y] (two numbers)");
      s.stick = vec2(st.j[0].get<float>(), st.j[1].get<float>());
    }
    out.samples.push_back(s);
  }
  // The course's own checks, placed where they fail.
  if (Status v = validate(out); !v) return r.fail(Node{top.j, v.error().where}, v.error().what);
  return true;
}

}  // namespace

Result<Course> parse_course_json(std::string_view text, const std::string& name) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return make_error("not valid JSON", "", name);
  Reader r{name, {}, false};
  Course out;
  if (!read_course(r, Node{j, ""}, out)) return r.error;
  return out;
}

Result<Course> read_course_file(const std::filesystem::path& path) {
  ANIMA_TRY(const auto bytes, read_file(path));
  return parse_course_json(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path.string());
}

std::string to_json(const Course& course) {
  json samples = json::array();
  for (const CourseSample& s : course.samples) {
    json o = {{"t", s.t}, {"stick", {s.stick.x, s.stick.y}}};
    if (s.jump) o["jump"] = true;
    samples.push_back(std::move(o));
  }
  return json{{"samples", std::move(samples)}}.dump(1);
}

}  // namespace anima::character
