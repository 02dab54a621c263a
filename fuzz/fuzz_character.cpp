// libFuzzer target: character files. The first byte picks a stick course (COURSE.json) or a
// character description; the rest goes to parse_course_json / parse_character_json. Beyond "no
// crash, no sanitizer report": an error names the file and says something; a parsed course
// validates, gives finite stick values in [-1, 1] everywhere, and writes back to JSON that reads
// to the same course; a parsed description's settings pass their own checks and its numbers are
// finite.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "anima/character/character_json.h"

namespace {

using namespace anima;

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_character: %s\n", what);
  std::abort();
}

void check_error(const Error& e) {
  if (e.file != "fuzz.json" || e.what.empty()) fail("an error without the file or a message");
}

void course(std::string_view text) {
  auto c = character::parse_course_json(text, "fuzz.json");
  if (!c) return check_error(c.error());
  if (!character::validate(*c)) fail("a parsed course does not validate");
  const float end = c->duration_s();
  for (int k = 0; k <= 16; ++k) {
    const character::LocomotionInput in = c->input_at(end * static_cast<float>(k) / 16.0f - 0.5f + static_cast<float>(k % 3));
    if (!std::isfinite(in.stick.x) || !std::isfinite(in.stick.y) || std::abs(in.stick.x) > 1.0f || std::abs(in.stick.y) > 1.0f)
      fail("a stick outside [-1, 1]");
  }
  auto back = character::parse_course_json(character::to_json(*c), "fuzz.json");
  if (!back || back->samples.size() != c->samples.size()) fail("a course does not read back as written");
  for (std::size_t i = 0; i < c->samples.size(); ++i)
    if (back->samples[i].t != c->samples[i].t || back->samples[i].stick != c->samples[i].stick || back->samples[i].jump != c->samples[i].jump)
      fail("a course sample changed on the way back");
}

void description(std::string_view text) {
  auto d = character::parse_character_json(text, "fuzz.json", "/base");
  if (!d) return check_error(d.error());
  if (!character::validate(d->locomotion)) fail("parsed locomotion settings do not validate");
  if (d->mesh.empty() || d->graph.empty()) fail("a description without its mesh or graph");
  const float numbers[] = {d->unit_m, d->jump_speed_mps, d->wall_lookahead_s, d->capsule.radius, d->capsule.height,
                           d->foot_lock.max_twist_rad, d->foot_placement.max_slope};
  for (float v : numbers)
    if (!std::isfinite(v)) fail("a non-finite number in a parsed description");
  if (!(d->capsule.height > 2.0f * d->capsule.radius)) fail("a capsule shorter than its caps");
  for (std::size_t i = 1; i < d->lods.size(); ++i)
    if (!(d->lods[i].screen_height < d->lods[i - 1].screen_height)) fail("LODs out of order");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  if (data[0] & 1)
    description(text);
  else
    course(text);
  return 0;
}
