// Course files: what is written reads back the same; every mistake is reported where it is.
#include <gtest/gtest.h>

#include "anima/character/character_json.h"

namespace anima::character {
namespace {

TEST(CourseJson, TheDefaultCourseReadsBackAsWritten) {
  const Course c = default_course();
  auto back = parse_course_json(to_json(c), "default.json");
  ASSERT_TRUE(back.has_value()) << back.error().message();
  ASSERT_EQ(back->samples.size(), c.samples.size());
  int jumps = 0;
  for (std::size_t k = 0; k < c.samples.size(); ++k) {
    EXPECT_FLOAT_EQ(back->samples[k].t, c.samples[k].t);
    EXPECT_FLOAT_EQ(back->samples[k].stick.x, c.samples[k].stick.x);
    EXPECT_FLOAT_EQ(back->samples[k].stick.y, c.samples[k].stick.y);
    EXPECT_EQ(back->samples[k].jump, c.samples[k].jump);
    jumps += back->samples[k].jump ? 1 : 0;
  }
  EXPECT_EQ(jumps, 1);
  // The stick is linear between samples, as in the issue's example.
  auto two = parse_course_json(R"({"samples": [{"t": 0, "stick": [0, 0]}, {"t": 2, "stick": [0.5, 1], "jump": true}]})");
  ASSERT_TRUE(two.has_value()) << two.error().message();
  const LocomotionInput mid = two->input_at(0.5f);
  EXPECT_FLOAT_EQ(mid.stick.x, 0.125f);
  EXPECT_FLOAT_EQ(mid.stick.y, 0.25f);
  EXPECT_FALSE(mid.jump);
  EXPECT_TRUE(two->input_at(3.0f).jump);
}

TEST(CourseJson, MistakesAreReportedByJsonPath) {
  struct Case {
    const char* text;
    const char* where;
    const char* what;  // part of the message
  };
  const Case cases[] = {
      {R"({"samples": [{"t": 0, "stik": [0, 0]}]})", "samples[0].stik", "unknown key"},
      {R"({"samples": [{"stick": [0, 0]}]})", "samples[0]", "missing \"t\""},
      {R"({"samples": [{"t": 0}, {"t": 1, "stick": [0, 1, 2]}]})", "samples[1].stick", "two numbers"},
      {R"({"samples": [{"t": 0}, {"t": 1, "stick": [0, 1.5]}]})", "samples[1].stick", "[-1, 1]"},
      {R"({"samples": [{"t": 1}, {"t": 0.5}]})", "samples[1].t", "increasing"},
      {R"({"samples": [{"t": 0, "jump": 1}]})", "samples[0].jump", "true or false"},
      {R"({"samples": []})", "samples", "at least one"},
      {R"({"sample": []})", "sample", "unknown key"},
      {R"({"samples": [{"t": 0})", "", "not valid JSON"},
  };
  for (const Case& c : cases) {
    auto r = parse_course_json(c.text, "c.json");
    ASSERT_FALSE(r.has_value()) << c.text;
    EXPECT_EQ(r.error().file, "c.json");
    EXPECT_EQ(r.error().where, c.where) << c.text;
    EXPECT_NE(r.error().what.find(c.what), std::string::npos) << c.text << " -> " << r.error().message();
  }
  EXPECT_FALSE(read_course_file("/nonexistent/course.json").has_value());
}

}  // namespace
}  // namespace anima::character
