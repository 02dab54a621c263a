#include "anima/core/progress.h"

#include <cstdio>

#include <unistd.h>

namespace anima {

Progress::Progress(std::string label, std::size_t total)
    : label_(std::move(label)), total_(total == 0 ? 1 : total), tty_(::isatty(STDERR_FILENO) != 0) {}

void Progress::step(std::size_t done) {
  if (tty_) {
    std::fprintf(stderr, "\r%s: %zu/%zu", label_.c_str(), done, total_);
    std::fflush(stderr);
    return;
  }
  // Non-terminal: one line per tenth, so CI logs stay readable.
  const std::size_t tenth = done * 10 / total_;
  if (tenth > last_reported_) {
    last_reported_ = tenth;
    std::fprintf(stderr, "%s: %zu/%zu\n", label_.c_str(), done, total_);
  }
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (tty_) std::fprintf(stderr, "\r%s: %zu/%zu done\n", label_.c_str(), total_, total_);
}

Progress::~Progress() { finish(); }

}  // namespace anima
