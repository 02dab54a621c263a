#pragma once
// Progress for long work, on stderr: "label: 37/120" rewritten in place on a terminal, one line
// every ~10% otherwise (so logs stay short).
#include <cstddef>
#include <string>

namespace anima {

class Progress {
 public:
  Progress(std::string label, std::size_t total);
  void step(std::size_t done);
  void finish();
  ~Progress();

 private:
  std::string label_;
  std::size_t total_;
  std::size_t last_reported_ = 0;
  bool tty_;
  bool finished_ = false;
};

}  // namespace anima
