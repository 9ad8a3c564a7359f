#include "pipeline/progress.h"

#include <unistd.h>

#include <cstdio>
#include <ostream>

namespace mrloc {

bool StderrIsTerminal() { return ::isatty(STDERR_FILENO) == 1; }

Progress::Progress(std::string label, long total, std::ostream& os, bool is_terminal, bool quiet)
    : label_(std::move(label)), total_(total), os_(os), tty_(is_terminal), quiet_(quiet),
      start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

Progress::~Progress() {
  if (!finished_ && tty_ && !quiet_ && done_ > 0) os_ << '\n';  // leave the terminal tidy
}

void Progress::Update(long done) {
  done_ = done;
  const auto now = std::chrono::steady_clock::now();
  const auto since = now - last_draw_;
  if ((tty_ && (since > std::chrono::milliseconds(100) || done == 1)) ||
      since > std::chrono::seconds(5)) {
    last_draw_ = now;
    Draw(false);
  }
}

void Progress::Finish() {
  if (finished_) return;
  done_ = total_;
  // In logs, work that ended within the first interval gets no line at all.
  const bool drew_before = last_draw_ != start_;
  if (tty_ || (drew_before && drawn_ != total_)) Draw(true);  // a log line says 100% once
  finished_ = true;
}

void Progress::Draw(bool final) {
  if (quiet_) return;
  drawn_ = done_;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double frac = total_ > 0 ? static_cast<double>(done_) / static_cast<double>(total_) : 1.0;
  const double eta = done_ > 0 ? elapsed * (1 - frac) / frac : 0;
  char buf[256];
  if (tty_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(frac * kWidth);
    std::string bar(filled, '#');
    bar.resize(kWidth, '.');
    std::snprintf(buf, sizeof buf, "\r%s [%s] %ld/%ld %3.0f%%  %.1fs  ETA %.1fs  ", label_.c_str(),
                  bar.c_str(), done_, total_, 100 * frac, elapsed, eta);
    os_ << buf;
    if (final) os_ << '\n';
  } else {
    std::snprintf(buf, sizeof buf, "%s: %ld/%ld (%.0f%%) %.1fs elapsed, ETA %.1fs\n",
                  label_.c_str(), done_, total_, 100 * frac, elapsed, eta);
    os_ << buf;
  }
  os_.flush();
}

}  // namespace mrloc
