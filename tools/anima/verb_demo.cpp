// anima demo [--out DIR] [--size WxH] [--seconds S]: the procedural character walks, then runs,
// rendered to DIR/demo.mp4 and DIR/demo.png with no asset files and no display.
// anima demo face [...]: the procedural head speaks (espeak-ng, lip-sync), to DIR/demo_face.mp4.
// anima demo ik [...] [--json]: the same character on uneven ground with foot placement, looking
// at and reaching for a moving target, to DIR/demo_ik.mp4 and DIR/demo_ik.png.
// anima demo character [--input COURSE.json] [...] [--json]: the Character driven by a stick
// course through a level on Bullet, to DIR/demo_character.mp4 and DIR/demo_character.png.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "anima/lipsync/audio_io.h"
#include "anima/lipsync/espeak.h"
#include "anima/lipsync/lipsync.h"
#include "anima/procedural/head.h"
#include "anima/procedural/humanoid.h"
#include "anima/character/character_json.h"
#include "anima/character_assets/character_asset.h"
#include "anima/demos/character.h"
#include "anima/demos/locomotion.h"
#include "anima/demos/face.h"
#include "anima/demos/ik.h"
#include "anima/demos/ragdoll.h"
#include "anima/render/video.h"
#include "verbs.h"

namespace anima::tool {
namespace {

// "960x540" -> width, height; anything else is a usage error naming what was given.
Result<std::pair<int, int>> parse_size(const std::string& size) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(size.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X'))
    return make_error("--size must look like 960x540, got '" + size + "'");
  return std::pair{w, h};
}

// What every demo takes: where, how big, how long, and whether to film.
struct FilmOptions {
  std::string out = "out", size = "960x540";
  float seconds = 6.0f;
  int fps = 30;
  bool no_video = false;
};

void add_film_options(CLI::App* verb, FilmOptions& opt) {
  verb->add_option("--out", opt.out, "Output folder (default out/; created when missing)");
  verb->add_option("--size", opt.size, "Frame size WxH (default 960x540)");
  verb->add_option("--seconds", opt.seconds, "Length in seconds (default " + std::to_string(int(opt.seconds)) + ")");
  verb->add_option("--fps", opt.fps, "Frames per second (default 30)");
  verb->add_flag("--no-video", opt.no_video, "Only write the contact sheet (no ffmpeg needed)");
}

// Copies the options into a demo's settings (demos::LocomotionDemoSettings, IkDemoSettings: the same
// fields; seconds where the demo has them); a usage error for a bad --size, or when a video is
// asked for and ffmpeg is missing.
template <class Settings>
Status apply_film_options(const FilmOptions& opt, Settings& settings) {
  auto size = parse_size(opt.size);
  if (!size) return size.error();
  settings.width = size->first;
  settings.height = size->second;
  if constexpr (requires { settings.seconds; }) settings.seconds = opt.seconds;  // a course decides its own
  settings.fps = opt.fps;
  settings.out_dir = opt.out;
  settings.video = !opt.no_video;
  if (settings.video)
    if (auto ffmpeg = render::find_ffmpeg(); !ffmpeg)
      return make_error(ffmpeg.error().what + " (or pass --no-video)", ffmpeg.error().where);
  return ok();
}

// Rounded to what the numbers mean (e.g. 1e5 per metre: 0.01 mm), not float noise.
double round_to(double v, double per_unit) { return std::round(v * per_unit) / per_unit + 0.0; }

// The demo's outputs: with --json its measurements `j` and the paths as one JSON line, else the
// paths one per line.
template <class Outputs>
void print_outputs(bool json, nlohmann::ordered_json j, const Outputs& outputs) {
  if (json) {
    j["video"] = outputs.video.string();
    j["sheet"] = outputs.sheet.string();
    std::cout << j.dump() << "\n";
  } else {
    if (!outputs.video.empty()) std::printf("%s\n", outputs.video.c_str());
    std::printf("%s\n", outputs.sheet.c_str());
  }
}

// Runs a measured demo on the procedural character: the film options into its settings, the
// render, a summary line on stderr, then the outputs' paths, or with --json the demo's
// measurements (to_json) and the paths.
template <class Settings, class Render, class Summary, class ToJson>
int run_measured_demo(const FilmOptions& film, bool json, Settings settings, Render render, Summary summary, ToJson to_json) {
  if (auto applied = apply_film_options(film, settings); !applied) return report_error(applied.error());
  const auto start = std::chrono::steady_clock::now();
  auto asset = procedural::make_humanoid();
  if (!asset) return report_error(asset.error());
  auto outputs = render(*asset, settings);
  if (!outputs) return report_error(outputs.error());
  summary(outputs->stats, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  print_outputs(json, to_json(outputs->stats), *outputs);
  return 0;
}

struct IkOptions {
  FilmOptions film{"out", "960x540", 8.0f, 30, false};
  bool json = false;
};

int run_demo_ik(const IkOptions& opt) {
  return run_measured_demo(
      opt.film, opt.json, demos::IkDemoSettings{},
      [](const Asset& a, const demos::IkDemoSettings& s) { return demos::render_ik_demo(a, s); },
      [](const demos::IkDemoStats& s, double seconds) {
        std::fprintf(stderr,
                     "anima: demo ik: %d frames, %.1f m walked, %.1f s; feet within %.1f mm of the ground (%d planted), "
                     "aim within %.3f deg (%d frames, %d clamped), hand on the target in %d frames, pelvis down to %.1f cm\n",
                     s.frames, s.distance_m, seconds, s.max_foot_error_m * 1000.0f, s.planted_foot_frames, s.max_aim_error_deg,
                     s.aim_frames, s.clamped_frames, s.reach_frames, s.pelvis_drop_min_m * 100.0f);
      },
      [](const demos::IkDemoStats& s) {
        return nlohmann::ordered_json{{"frames", s.frames},
                                      {"max_foot_error_m", round_to(s.max_foot_error_m, 1e5)},
                                      {"planted_foot_frames", s.planted_foot_frames},
                                      {"max_aim_error_deg", round_to(s.max_aim_error_deg, 1e4)},
                                      {"aim_frames", s.aim_frames},
                                      {"clamped_frames", s.clamped_frames},
                                      {"reach_frames", s.reach_frames},
                                      {"max_reach_error_m", round_to(s.max_reach_error_m, 1e5)},
                                      {"pelvis_drop_min_m", round_to(s.pelvis_drop_min_m, 1e5)},
                                      {"distance_m", round_to(s.distance_m, 1e3)}};
      });
}

struct RagdollOptions {
  FilmOptions film{"out", "960x540", 8.0f, 30, false};  // time to fall, lie still and get up
  bool json = false;
};

int run_demo_ragdoll(const RagdollOptions& opt) {
  return run_measured_demo(
      opt.film, opt.json, demos::RagdollDemoSettings{},
      [](const Asset& a, const demos::RagdollDemoSettings& s) { return demos::render_ragdoll_demo(a, s); },
      [](const demos::RagdollDemoStats& s, double seconds) {
        std::fprintf(stderr,
                     "anima: demo ragdoll: %d frames, %.1f s; hit at %.1f s (the switch moved joints %.2f mm), at rest at %.1f s, "
                     "bodies at most %.1f mm into the ground, joints at most %.2f deg past their limits; lay face %s, got up with %s "
                     "(its chest %.0f deg from the first frame's) on %.2f m\n",
                     s.frames, seconds, s.hit_time_s, s.switch_jump_m * 1000.0f, s.rest_time_s, s.deepest_m * 1000.0f, s.worst_limit_deg,
                     s.facing.c_str(), s.get_up_clip.c_str(), s.get_up_front_mismatch_deg, s.get_up_ground_m);
      },
      [](const demos::RagdollDemoStats& s) {
        return nlohmann::ordered_json{{"frames", s.frames},
                                      {"hit_time_s", round_to(s.hit_time_s, 1e3)},
                                      {"switch_jump_m", round_to(s.switch_jump_m, 1e5)},
                                      {"rest_time_s", round_to(s.rest_time_s, 1e3)},
                                      {"deepest_m", round_to(s.deepest_m, 1e5)},
                                      {"worst_limit_deg", round_to(s.worst_limit_deg, 1e3)},
                                      {"facing", s.facing},
                                      {"get_up_clip", s.get_up_clip},
                                      {"get_up_front_mismatch_deg", round_to(s.get_up_front_mismatch_deg, 1e2)},
                                      {"get_up_ground_m", round_to(s.get_up_ground_m, 1e4)},
                                      {"final_hips_height_m", round_to(s.final_hips_height_m, 1e4)}};
      });
}

struct CharacterOptions {
  FilmOptions film{"out", "960x540", 0.0f, 30, false};  // the course decides how long
  std::string input, character;
  bool json = false;
};

constexpr const char* kFootPoints[4] = {"left ankle", "left toe", "right ankle", "right toe"};

int run_demo_character(const CharacterOptions& opt) {
  demos::CharacterDemoSettings settings;
  if (auto applied = apply_film_options(opt.film, settings); !applied) return report_error(applied.error());
  if (!opt.input.empty()) {
    auto course = character::read_course_file(opt.input);
    if (!course) return report_error(course.error());
    settings.course = std::move(*course);
  }
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<character::CharacterAsset> type;
  Result<Asset> asset = make_error("no asset");
  if (!opt.character.empty()) {
    auto loaded = character::CharacterAsset::load_file(opt.character);
    if (!loaded) return report_error(loaded.error());
    type = std::move(*loaded);
    for (const std::string& r : type->repairs()) std::fprintf(stderr, "anima: %s\n", r.c_str());
    settings.character = &type->setup();
    settings.feet = type->foot_points();
    asset = type->mesh();
  } else {
    asset = procedural::make_humanoid();
  }
  if (!asset) return report_error(asset.error());
  auto outputs = demos::render_character_demo(*asset, settings);
  if (!outputs) return report_error(outputs.error());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const demos::CharacterDemoStats& s = outputs->stats;
  const character::CourseMetrics& m = s.metrics;
  std::fprintf(stderr,
               "anima: demo character: %.1f s course, %d frames at 60 Hz (%d filmed), %.1f m, %.1f s; 90%% of the run in %.3f s, "
               "stopped in %.3f s, response %.1f ms, turns up to %.0f deg/s, foot slide %.1f cm (steady %.1f cm), root on the "
               "capsule to %.2f cm, %.2f m from the wall at the closest\n",
               s.course_s, m.frames, s.film_frames, s.distance_m, seconds, m.time_to_90pct_run_s, m.stop_time_s, m.response_latency_ms,
               m.max_turn_rate_dps, m.foot_slide_max_cm, m.foot_slide_steady_max_cm, m.capsule_pose_gap_cm, s.wall_gap_m);
  print_outputs(opt.json, nlohmann::ordered_json{{"foot_slide_max_cm", round_to(m.foot_slide_max_cm, 1e2)},
                             {"foot_slide_steady_max_cm", round_to(m.foot_slide_steady_max_cm, 1e2)},
                             {"foot_slide_worst_t_s", round_to(m.foot_slide_worst_t_s, 1e3)},
                             {"foot_slide_worst_point", kFootPoints[m.foot_slide_worst_point & 3]},
                             {"time_to_90pct_run_s", round_to(m.time_to_90pct_run_s, 1e4)},
                             {"stop_time_s", round_to(m.stop_time_s, 1e4)},
                             {"max_turn_rate_dps", round_to(m.max_turn_rate_dps, 1e2)},
                             {"response_latency_ms", round_to(m.response_latency_ms, 1e2)},
                             {"capsule_pose_gap_cm", round_to(m.capsule_pose_gap_cm, 1e3)},
                             {"frames", m.frames},
                             {"contacts", m.contacts},
                             {"film_frames", s.film_frames},
                             {"course_s", round_to(s.course_s, 1e3)},
                             {"distance_m", round_to(s.distance_m, 1e3)},
                             {"highest_ground_m", round_to(s.highest_ground_m, 1e4)},
                             {"jump_height_m", round_to(s.jump_height_m, 1e4)},
                             {"wall_gap_m", round_to(s.wall_gap_m, 1e4)}},
                *outputs);
  return 0;
}

struct FaceOptions {
  FilmOptions film{"out", "960x540", 0.0f, 30, false};  // 0 s: the speech's length plus a second
  std::string text = "Hello! I'm anima's procedural head. I blink, look about, and smile while I speak. Maybe you'll put me in a game?";
  std::string voice = "en-us", method = "auto", model;
  std::uint64_t seed = 7;
  bool json = false;
};

// Speech first (espeak-ng says the text; lip-sync finds the mouth shapes in the sound, as it
// would in a recording), then the film.
int run_demo_face(const FaceOptions& opt) {
  demos::FaceDemoSettings settings;
  if (auto applied = apply_film_options(opt.film, settings); !applied) return report_error(applied.error());
  settings.seed = opt.seed;
  if (std::none_of(opt.text.begin(), opt.text.end(), [](char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0; }))
    return report_error(make_error("--text has no words to say, got '" + opt.text + "'"));
  const auto start = std::chrono::steady_clock::now();
  lipsync::SpeakOptions speak_options;
  speak_options.voice = opt.voice;
  auto spoken = lipsync::speak(opt.text, speak_options);
  if (!spoken) return report_error(spoken.error());
  std::error_code ec;
  std::filesystem::create_directories(opt.film.out, ec);
  if (ec) return report_error(make_error("cannot create the output folder: " + ec.message(), {}, opt.film.out));
  const std::filesystem::path sound = std::filesystem::path(opt.film.out) / "demo_face.wav";
  if (auto w = lipsync::write_wav(sound, spoken->audio); !w) return report_error(w.error());
  lipsync::LipsyncSettings ls;
  ls.dialog = opt.text;
  if (opt.method == "aligned") ls.method = lipsync::Method::kAligned;
  else if (opt.method == "recognized") ls.method = lipsync::Method::kRecognized;
  else if (opt.method == "amplitude") ls.method = lipsync::Method::kAmplitude;
  else if (opt.method != "auto") return report_error(make_error("--method must be auto, aligned, recognized or amplitude, got '" + opt.method + "'"));
  if (!opt.model.empty()) ls.recognizer.model_dir = opt.model;
  auto synced = lipsync::lipsync(spoken->audio, ls);
  if (!synced) return report_error(synced.error().in_file(sound.string()));
  if (!synced->note.empty()) std::fprintf(stderr, "anima: demo face: %s\n", synced->note.c_str());
  settings.speech = synced->track;
  if (settings.video) settings.sound = sound;

  auto head = procedural::make_head();
  if (!head) return report_error(head.error());
  auto outputs = demos::render_face_demo(*head, settings);
  if (!outputs) return report_error(outputs.error());
  const demos::FaceDemoStats& s = outputs->stats;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr,
               "anima: demo face: %d frames, %.1f s; %.2f s of speech, %zu mouth cues (%s); %d blinks, %d saccades, %d emotion changes; "
               "lips apart at most %.1f mm when closed (%d A cues), at least %.1f mm wide open (%d D cues); lids %.1f mm apart "
               "shut (%d frames), %.1f mm open\n",
               s.frames, seconds, spoken->audio.duration_s(), settings.speech.cues.size(), lipsync::method_name(synced->method), s.blinks,
               s.saccades, s.emotion_changes, s.closed_lip_gap_max_m * 1000.0f, s.closed_cues, s.open_lip_gap_min_m * 1000.0f,
               s.open_cues, s.shut_lid_gap_max_m * 1000.0f, s.shut_frames, s.open_lid_gap_max_m * 1000.0f);
  print_outputs(opt.json, nlohmann::ordered_json{{"frames", s.frames},
                             {"speech_s", round_to(spoken->audio.duration_s(), 1e3)},
                             {"method", lipsync::method_name(synced->method)},
                             {"cues", settings.speech.cues.size()},
                             {"blinks", s.blinks},
                             {"saccades", s.saccades},
                             {"emotion_changes", s.emotion_changes},
                             {"closed_cues", s.closed_cues},
                             {"closed_lip_gap_max_m", round_to(s.closed_lip_gap_max_m, 1e5)},
                             {"open_cues", s.open_cues},
                             {"open_lip_gap_min_m", round_to(s.open_lip_gap_min_m, 1e5)},
                             {"lip_gap_max_m", round_to(s.lip_gap_max_m, 1e5)},
                             {"shut_frames", s.shut_frames},
                             {"shut_lid_gap_max_m", round_to(s.shut_lid_gap_max_m, 1e5)},
                             {"open_lid_gap_max_m", round_to(s.open_lid_gap_max_m, 1e5)},
                             {"max_smile", round_to(s.max_smile, 1e3)},
                             {"max_wrinkles", {{"forehead", round_to(s.max_wrinkles[0], 1e3)}, {"brows", round_to(s.max_wrinkles[1], 1e3)},
                                               {"smile_l", round_to(s.max_wrinkles[2], 1e3)}, {"smile_r", round_to(s.max_wrinkles[3], 1e3)}}},
                             {"sound", sound.string()}},
                *outputs);
  return 0;
}

}  // namespace

void add_demo_verb(CLI::App& app) {
  auto opt = std::make_shared<FilmOptions>();
  CLI::App* verb = app.add_subcommand("demo", "Render the built-in demo: a procedural character walks, then runs");
  verb->footer(
      "Builds the procedural humanoid (no asset files), crossfades its walk into its run halfway through\n"
      "(0.5 s, phase-synchronized, root motion continuous), and films it with a following camera at a\n"
      "3/4 front view. Writes DIR/demo.mp4 (needs ffmpeg) and DIR/demo.png (a contact sheet of 12 frames).\n"
      "Examples:\n"
      "  anima demo\n"
      "  anima demo --out /tmp/demo --size 640x360 --seconds 4\n"
      "  anima demo --no-video\n"
      "  anima demo ik               (the IK demo: see anima demo ik --help)\n"
      "  anima demo ragdoll          (the ragdoll demo: see anima demo ragdoll --help)\n"
      "  anima demo character        (the Character demo: see anima demo character --help)\n"
      "  anima demo face             (the face demo: see anima demo face --help)");
  add_film_options(verb, *opt);

  // `anima demo ik`: a subcommand of demo. Only demo is in the verb registry; its callback
  // hands over when ik was given (both count as parsed then).
  auto ik_opt = std::make_shared<IkOptions>();
  CLI::App* ik = verb->add_subcommand("ik", "The IK demo: foot placement on uneven ground, look-at and reach");
  ik->footer(
      "The procedural character walks over rolling hills and a 12 cm step up and down; foot placement\n"
      "(raycasts, pelvis drop, two-bone legs, feet turned to the slope) keeps its feet on the ground.\n"
      "A target flies around in front of it: the head looks at it (aim IK spread over spine, chest,\n"
      "neck and head, within yaw/pitch limits) and the right hand reaches for it when it is within\n"
      "reach (two-bone IK, faded in and out over 0.3 s). Writes DIR/demo_ik.mp4 (needs ffmpeg) and\n"
      "DIR/demo_ik.png (a contact sheet of 12 frames). --json prints what was measured on the solved\n"
      "poses: frames, max_foot_error_m (planted soles to the terrain), max_aim_error_deg (within the\n"
      "limits), reach_frames, pelvis_drop_min_m, ...\n"
      "Examples:\n"
      "  anima demo ik\n"
      "  anima demo ik --out /tmp/ik --size 640x360 --seconds 4\n"
      "  anima demo ik --seconds 2 --size 320x180 --no-video --json");
  add_film_options(ik, ik_opt->film);
  ik->add_flag("--json", ik_opt->json, "Print the measurements as JSON on stdout");

  auto rd_opt = std::make_shared<RagdollOptions>();
  CLI::App* rd = verb->add_subcommand("ragdoll", "The ragdoll demo: hit while walking, falls onto steps, gets up");
  rd->footer(
      "The procedural character walks toward a flight of steps and is shoved from behind at 1.5 s: a ragdoll\n"
      "(Bullet; one body per body part fitted to its skin, hinge knees and elbows, cone-twist elsewhere) takes\n"
      "over its pose and motion, falls onto the steps and comes to rest; then its pose blends into a get-up\n"
      "clip (from the front or the back, as its chest faces) placed where it lies, on the step it landed on. Writes\n"
      "DIR/demo_ragdoll.mp4 (needs ffmpeg) and DIR/demo_ragdoll.png. --json prints what was measured: the\n"
      "switch's joint jump, the deepest body, the worst joint past its limits, when it came to rest, facing.\n"
      "Examples:\n"
      "  anima demo ragdoll\n"
      "  anima demo ragdoll --seconds 8 --size 320x180 --no-video --json");
  add_film_options(rd, rd_opt->film);
  rd->add_flag("--json", rd_opt->json, "Print the measurements as JSON on stdout");

  auto ch_opt = std::make_shared<CharacterOptions>();
  CLI::App* ch = verb->add_subcommand("character", "The Character demo: a stick course through a level (ramp, steps, a wall)");
  ch->footer(
      "The procedural character driven by a stick course: stand, a full push (the walk start, up to a run, up a\n"
      "ramp onto a platform), let go (a stop), a gentle push (a slow walk down two steps), a run into a low wall\n"
      "(it stops there and stands), the stick reversed (a 180-degree turn), stop, a jump. Root motion drives a\n"
      "Bullet capsule; foot placement and foot locking keep the feet on the ground. The capsule (cyan) and the\n"
      "stick (an orange arrow, 1 m at full push) are drawn. Writes DIR/demo_character.mp4 (needs ffmpeg) and\n"
      "DIR/demo_character.png. --input reads a course: {\"samples\": [{\"t\": 0, \"stick\": [0, 0], \"jump\": false}, ...]}\n"
      "(stick [x right, y forward] linear between samples, jump held until the next sample). --json prints what was\n"
      "measured on the final poses at 60 Hz: foot_slide_max_cm, time_to_90pct_run_s, stop_time_s, max_turn_rate_dps,\n"
      "response_latency_ms, capsule_pose_gap_cm, frames, ...\n"
      "Examples:\n"
      "  anima demo character\n"
      "  anima demo character --input COURSE.json --out /tmp/character\n"
      "  anima demo character --character pab.character.json   (a described character: its mesh, clips, graph)\n"
      "  anima demo character --size 320x180 --no-video --json");
  ch->add_option("--input", ch_opt->input, "A stick course (COURSE.json); default: the built-in course (16.5 s)");
  ch->add_option("--character", ch_opt->character, "A character description (anima character check) instead of the procedural one");
  ch->add_option("--out", ch_opt->film.out, "Output folder (default out/; created when missing)");
  ch->add_option("--size", ch_opt->film.size, "Frame size WxH (default 960x540)");
  ch->add_option("--fps", ch_opt->film.fps, "Film frames per second, dividing 60 (default 30)");
  ch->add_flag("--no-video", ch_opt->film.no_video, "Only write the contact sheet (no ffmpeg needed)");
  ch->add_flag("--json", ch_opt->json, "Print the measurements as JSON on stdout");

  auto face_opt = std::make_shared<FaceOptions>();
  CLI::App* fc = verb->add_subcommand("face", "The face demo: a procedural head speaks, blinks, looks about and smiles");
  fc->footer(
      "espeak-ng speaks the text; lip-sync turns the sound into mouth shapes (aligned to the text with pocketsphinx,\n"
      "as for a recording; the amplitude method when the model is missing); the face controller drives the\n"
      "procedural head's morph targets with them, with procedural blinks, saccades around a gaze on the camera\n"
      "(one glance away), emotions changing while it talks (neutral, a smile, surprise, a smile) and a little\n"
      "head sway. Writes DIR/demo_face.wav, DIR/demo_face.mp4 (the sound muxed in; needs ffmpeg) and\n"
      "DIR/demo_face.png. --seconds 0 (the default) lasts the speech plus a second. --json prints what was\n"
      "measured on the morphed mesh: the lips' gap on closed (A) and wide open (D) shapes, the lids' gap in\n"
      "blinks, how many blinks, saccades and emotion changes.\n"
      "Examples:\n"
      "  anima demo face\n"
      "  anima demo face --text \"Bob bought a big map.\" --voice en-gb\n"
      "  anima demo face --size 480x270 --no-video --json");
  add_film_options(fc, face_opt->film);
  fc->add_option("--text", face_opt->text, "What the head says");
  fc->add_option("--voice", face_opt->voice, "espeak-ng voice (default en-us; en-gb, en-us+f3, ...)");
  fc->add_option("--method", face_opt->method, "Lip-sync method: auto (default), aligned, recognized, amplitude");
  fc->add_option("--model", face_opt->model, "pocketsphinx model folder (default /usr/share/pocketsphinx/model/en-us)");
  fc->add_option("--seed", face_opt->seed, "Seed of the blinks and saccades (default 7)");
  fc->add_flag("--json", face_opt->json, "Print the measurements as JSON on stdout");

  add_verb(app, verb, [opt, ik, ik_opt, rd, rd_opt, ch, ch_opt, fc, face_opt]() -> int {
    if (ik->parsed()) return run_demo_ik(*ik_opt);
    if (ch->parsed()) return run_demo_character(*ch_opt);
    if (rd->parsed()) return run_demo_ragdoll(*rd_opt);
    if (fc->parsed()) return run_demo_face(*face_opt);
    demos::LocomotionDemoSettings settings;
    if (auto applied = apply_film_options(*opt, settings); !applied) return report_error(applied.error());
    const auto start = std::chrono::steady_clock::now();
    auto asset = procedural::make_humanoid();
    if (!asset) return report_error(asset.error());
    auto outputs = demos::render_locomotion_demo(*asset, settings);
    if (!outputs) return report_error(outputs.error());
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "anima: demo: %d frames, %.1f m travelled, %.1f s\n", outputs->frames, outputs->distance_m,
                 seconds);
    if (!outputs->video.empty()) std::printf("%s\n", outputs->video.c_str());
    std::printf("%s\n", outputs->sheet.c_str());
    return 0;
  });
}

}  // namespace anima::tool
