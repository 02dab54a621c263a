#include "anima/render/video.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "anima/core/file.h"

extern char** environ;

namespace anima::render {

struct VideoWriter::State {
  std::filesystem::path path;
  std::filesystem::path temp_path;
  std::filesystem::path log_path;
  int width = 0;
  int height = 0;
  int fd = -1;  // our end of the socket that is ffmpeg's stdin
  pid_t pid = -1;
  std::size_t frames = 0;
  bool finished = false;

  // Last lines ffmpeg wrote on stderr, for error messages.
  std::string log_tail() const {
    std::ifstream in(log_path);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
    if (text.size() > 600) text = "..." + text.substr(text.size() - 600);
    for (char& c : text)
      if (c == '\n') c = ' ';
    return text.empty() ? "no message" : text;
  }

  // Closes the stream and reaps ffmpeg; returns its exit status (-1 when it died by a signal).
  int close_and_wait() {
    if (fd >= 0) {
      ::close(fd);
      fd = -1;
    }
    if (pid <= 0) return -1;
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    pid = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  void abandon() {
    if (pid > 0) {
      if (fd >= 0) {
        ::close(fd);
        fd = -1;
      }
      ::kill(pid, SIGTERM);
      close_and_wait();
    }
    std::error_code ec;
    std::filesystem::remove(temp_path, ec);
    std::filesystem::remove(log_path, ec);
  }
};

Result<std::filesystem::path> find_ffmpeg() {
  if (const char* env = std::getenv("ANIMA_FFMPEG"); env != nullptr && *env != '\0') {
    if (::access(env, X_OK) == 0) return std::filesystem::path(env);
    return make_error(std::string("ANIMA_FFMPEG is '") + env + "', which is not an executable file", "ffmpeg");
  }
  const char* path_env = std::getenv("PATH");
  std::stringstream dirs(path_env != nullptr ? path_env : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::filesystem::path candidate = std::filesystem::path(dir) / "ffmpeg";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return make_error("ffmpeg is not installed (not found on PATH): install it (apt-get install ffmpeg) to write "
                    ".mp4 or .gif, or write .png instead",
                    "ffmpeg");
}

VideoWriter::VideoWriter(std::unique_ptr<State> state) : state_(std::move(state)) {}
VideoWriter::VideoWriter(VideoWriter&&) noexcept = default;
VideoWriter& VideoWriter::operator=(VideoWriter&& other) noexcept {
  if (this != &other) {
    if (state_ && !state_->finished) state_->abandon();
    state_ = std::move(other.state_);
  }
  return *this;
}
VideoWriter::~VideoWriter() {
  if (state_ && !state_->finished) state_->abandon();
}

std::size_t VideoWriter::frames_written() const { return state_ ? state_->frames : 0; }

Result<VideoWriter> VideoWriter::open(const std::filesystem::path& path, int width, int height, int fps,
                                      const std::filesystem::path& audio) {
  const std::string file = path.string();
  const std::string ext = extension_of(path);
  if (ext != ".mp4" && ext != ".gif")
    return make_error("cannot write '" + ext + "' video: use .mp4 or .gif", {}, file);
  if (width < 2 || height < 2 || width > 8192 || height > 8192)
    return make_error("video size " + std::to_string(width) + "x" + std::to_string(height) + " is out of range (2..8192)",
                      {}, file);
  if (fps < 1 || fps > 240) return make_error("fps " + std::to_string(fps) + " is out of range (1..240)", {}, file);
  if (!audio.empty()) {
    if (ext != ".mp4") return make_error("only .mp4 videos can carry sound", {}, file);
    std::error_code exists_ec;
    if (!std::filesystem::is_regular_file(audio, exists_ec))
      return make_error("sound file '" + audio.string() + "' does not exist", {}, file);
  }
  std::error_code ec;
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(dir, ec))
    return make_error("folder '" + dir.string() + "' does not exist", {}, file);
  ANIMA_TRY(std::filesystem::path ffmpeg, find_ffmpeg());

  auto state = std::make_unique<State>();
  state->path = path;
  state->width = width;
  state->height = height;
  const std::string pid = std::to_string(::getpid());
  state->temp_path = dir / ("." + path.filename().string() + ".partial-" + pid);
  std::string log_template = (std::filesystem::temp_directory_path(ec) / "anima-ffmpeg-XXXXXX").string();
  std::vector<char> log_name(log_template.begin(), log_template.end());
  log_name.push_back('\0');
  const int log_fd = ::mkstemp(log_name.data());
  if (log_fd < 0) return make_error(std::string("cannot create a log file for ffmpeg: ") + std::strerror(errno), "ffmpeg", file);
  ::close(log_fd);
  state->log_path = log_name.data();

  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  std::vector<std::string> args = {ffmpeg.string(), "-hide_banner", "-nostats", "-loglevel", "error", "-y",
                                   "-f", "rawvideo", "-pix_fmt", "rgba", "-s", size, "-r", std::to_string(fps),
                                   "-i", "-"};
  if (!audio.empty()) {
    args.emplace_back("-i");
    args.push_back(audio.string());
    for (const char* a : {"-map", "0:v", "-map", "1:a", "-c:a", "aac", "-b:a", "128k"}) args.emplace_back(a);
  }
  if (ext == ".mp4") {
    // H.264 in yuv420p needs even dimensions: pad odd ones by a pixel rather than refuse.
    for (const char* a : {"-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-preset", "fast", "-crf", "20",
                          "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4"})
      args.emplace_back(a);
  } else {
    // One palette for the whole clip (stats over changing pixels), ordered dithering so
    // gradients do not crawl between frames.
    for (const char* a : {"-vf",
                          "split[a][b];[a]palettegen=stats_mode=diff[p];[b][p]paletteuse=dither=bayer:bayer_scale=4:"
                          "diff_mode=rectangle",
                          "-loop", "0", "-f", "gif"})
      args.emplace_back(a);
  }
  args.push_back(state->temp_path.string());

  int sv[2];
  // A socket rather than a pipe: send(MSG_NOSIGNAL) reports a dead ffmpeg as EPIPE instead of
  // killing this process with SIGPIPE, without touching the process's signal handlers.
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    return make_error(std::string("cannot create a socket for ffmpeg: ") + std::strerror(errno), "ffmpeg", file);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, sv[1], STDIN_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, state->log_path.c_str(), O_WRONLY | O_TRUNC, 0600);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t child = -1;
  const int rc = ::posix_spawn(&child, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(sv[1]);
  if (rc != 0) {
    ::close(sv[0]);
    std::filesystem::remove(state->log_path, ec);
    return make_error("cannot start " + ffmpeg.string() + ": " + std::strerror(rc), "ffmpeg", file);
  }
  state->fd = sv[0];
  state->pid = child;
  return VideoWriter(std::move(state));
}

Status VideoWriter::write(const Image& frame) {
  if (!state_ || state_->finished) return make_error("VideoWriter: write after finish");
  State& s = *state_;
  if (frame.width != s.width || frame.height != s.height ||
      frame.rgba8.size() != static_cast<std::size_t>(s.width) * s.height * 4)
    return make_error("frame " + std::to_string(s.frames) + " is " + std::to_string(frame.width) + "x" +
                          std::to_string(frame.height) + ", the video is " + std::to_string(s.width) + "x" +
                          std::to_string(s.height),
                      {}, s.path.string());
  const std::uint8_t* data = frame.rgba8.data();
  std::size_t left = frame.rgba8.size();
  while (left > 0) {
    const ssize_t n = ::send(s.fd, data, left, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      const int code = s.close_and_wait();
      Error e = make_error("ffmpeg stopped while receiving frame " + std::to_string(s.frames) + " (" +
                               std::strerror(err) + ", exit status " + std::to_string(code) + "): " + s.log_tail(),
                           "ffmpeg", s.path.string());
      s.abandon();
      s.finished = true;
      return e;
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  ++s.frames;
  return ok();
}

Status VideoWriter::finish() {
  if (!state_ || state_->finished) return make_error("VideoWriter: finish called twice");
  State& s = *state_;
  s.finished = true;
  const std::string file = s.path.string();
  if (s.frames == 0) {
    s.abandon();
    return make_error("no frames were written", {}, file);
  }
  const int code = s.close_and_wait();
  if (code != 0) {
    Error e = make_error("ffmpeg failed (exit status " + std::to_string(code) + "): " + s.log_tail(), "ffmpeg", file);
    s.abandon();
    return e;
  }
  std::error_code ec;
  std::filesystem::rename(s.temp_path, s.path, ec);
  if (ec) {
    s.abandon();
    return make_error("cannot move the finished video into place: " + ec.message(), {}, file);
  }
  std::filesystem::remove(s.log_path, ec);
  return ok();
}

}  // namespace anima::render
