#pragma once
// VideoWriter: encodes RGBA8 frames to .mp4 (H.264, yuv420p) or .gif (with a generated
// palette) by piping raw frames into the `ffmpeg` program. The output is written to a temporary
// name beside the target and renamed into place by finish(), so a failed or abandoned encode
// leaves no half file behind.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "anima/core/result.h"
#include "anima/skin/mesh.h"

namespace anima::render {

class VideoWriter {
 public:
  // Starts ffmpeg for a video of width x height at fps. The format comes from the extension
  // (.mp4 or .gif). Odd sizes are padded to even for H.264. `audio` (any file ffmpeg reads, e.g.
  // a WAV) is muxed in as AAC, .mp4 only; the video lasts as long as the longer of the two.
  // Errors: unknown extension, bad size or fps, a missing sound file or sound in a GIF, ffmpeg
  // not found on PATH (or at $ANIMA_FFMPEG), ffmpeg failing to start.
  static Result<VideoWriter> open(const std::filesystem::path& path, int width, int height, int fps,
                                  const std::filesystem::path& audio = {});

  VideoWriter(VideoWriter&&) noexcept;
  VideoWriter& operator=(VideoWriter&&) noexcept;
  ~VideoWriter();  // without finish(): stops ffmpeg and removes the temporary file

  // Sends one frame (must be width x height). An error here means ffmpeg stopped; its own
  // message is included.
  Status write(const Image& frame);

  // Closes the stream, waits for ffmpeg and renames the result into place.
  Status finish();

  std::size_t frames_written() const;

 private:
  struct State;
  explicit VideoWriter(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// Path of the ffmpeg executable that VideoWriter would run, or an Error saying it is missing.
Result<std::filesystem::path> find_ffmpeg();

}  // namespace anima::render
