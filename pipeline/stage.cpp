#include "pipeline/stage.h"

#include <cstdio>
#include <fstream>
#include <ostream>

#include "datasets/io/csv.h"
#include "datasets/io/image_list.h"

namespace mrloc {
namespace fs = std::filesystem;

Fingerprint& Fingerprint::Add(const std::string& s) {
  for (unsigned char c : s) h_ = (h_ ^ c) * 1099511628211ull;
  h_ = (h_ ^ 0xff) * 1099511628211ull;
  return *this;
}

Fingerprint& Fingerprint::File(const fs::path& p) {
  std::error_code ec;
  Add(p.string());
  const auto size = fs::file_size(p, ec);
  Add(ec ? std::string("missing") : std::to_string(size));
  const auto t = fs::last_write_time(p, ec);
  Add(ec ? std::string("-") : std::to_string(t.time_since_epoch().count()));
  return *this;
}

Fingerprint& Fingerprint::ImageList(const fs::path& csv) {
  File(csv);
  for (const ImageListRow& row : ReadImageList(csv)) File(row.path);
  return *this;
}

std::string Fingerprint::Hex() const {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h_));
  return buf;
}

StageRunner::StageRunner(bool force, std::vector<StageStatus>* stages, std::vector<std::string>* warnings,
                         std::ostream* log)
    : force_(force), stages_(stages), warnings_(warnings), log_(log) {}

bool StageRunner::Cached(const std::string& name, const fs::path& dir, const std::string& fingerprint,
                         const std::function<void(std::vector<std::string>&)>& body,
                         const std::function<bool()>& outputs_exist) {
  const auto t0 = std::chrono::steady_clock::now();
  bool cached = false;
  if (!force_) {
    std::ifstream in(dir / ".fingerprint");
    std::string s;
    cached = in && std::getline(in, s) && s == fingerprint && (!outputs_exist || outputs_exist());
  }
  if (!cached) {
    fs::create_directories(dir);
    std::vector<std::string> warnings;
    body(warnings);
    std::string text;
    for (const auto& w : warnings) text += w + "\n";
    WriteFileAtomic(dir / "warnings.txt", text);
    WriteFileAtomic(dir / ".fingerprint", fingerprint + "\n");
  }
  std::ifstream in(dir / "warnings.txt");
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) warnings_->push_back(line);
  Done(name, cached, t0);
  return cached;
}

void StageRunner::Always(const std::string& name, const std::function<void(std::vector<std::string>&)>& body) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> warnings;
  body(warnings);
  warnings_->insert(warnings_->end(), warnings.begin(), warnings.end());
  Done(name, false, t0);
}

void StageRunner::Done(const std::string& name, bool cached, std::chrono::steady_clock::time_point t0) {
  stages_->push_back({name, cached, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()});
  if (log_) *log_ << "mrloc process: " << name << (cached ? " (cached)" : "") << "\n";
}

}  // namespace mrloc
