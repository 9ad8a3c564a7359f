// Progress on long work, on stderr: a bar with rate and ETA when stderr is a terminal, plain
// lines (at most one per 5 s, and at the end) otherwise, so logs stay readable.
#pragma once

#include <chrono>
#include <iosfwd>
#include <string>

namespace mrloc {

class Progress {
 public:
  // `quiet` suppresses all output (used by tests and by --quiet).
  Progress(std::string label, long total, std::ostream& os, bool is_terminal, bool quiet = false);
  ~Progress();
  void Update(long done);
  void Finish();

 private:
  void Draw(bool final);
  std::string label_;
  long total_;
  long done_ = 0;
  long drawn_ = -1;  // done_ when last drawn
  std::ostream& os_;
  bool tty_;
  bool quiet_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

// Whether stderr is a terminal.
bool StderrIsTerminal();

}  // namespace mrloc
