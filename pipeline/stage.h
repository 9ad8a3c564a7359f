// The stage runner of `mrloc process`: a stage's outputs live in one folder with the
// fingerprint of its inputs and options (.fingerprint) and its warnings (warnings.txt). A stage
// whose fingerprint is unchanged is not rerun; its warnings are reported again from the file.
// The fingerprint is written last, so an interrupted stage reruns.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace mrloc {

// FNV-1a over strings and over files' path, size and modification time.
class Fingerprint {
 public:
  Fingerprint& Add(const std::string& s);
  Fingerprint& File(const std::filesystem::path& p);
  // An image list and every file it names.
  Fingerprint& ImageList(const std::filesystem::path& csv);
  std::string Hex() const;

 private:
  std::uint64_t h_ = 1469598103934665603ull;
};

struct StageStatus {
  std::string name;
  bool cached = false;
  double seconds = 0;
};

class StageRunner {
 public:
  // Statuses and warnings are appended to *stages and *warnings; `log` (may be null) gets one
  // line per stage. `force` reruns every cached stage.
  StageRunner(bool force, std::vector<StageStatus>* stages, std::vector<std::string>* warnings, std::ostream* log);

  // Runs body(warnings) into `dir` unless dir holds `fingerprint` and `outputs_exist()` (if
  // given) is true. Returns whether it was cached.
  bool Cached(const std::string& name, const std::filesystem::path& dir, const std::string& fingerprint,
              const std::function<void(std::vector<std::string>& warnings)>& body,
              const std::function<bool()>& outputs_exist = {});
  // A stage that is never cached (checks, the report).
  void Always(const std::string& name, const std::function<void(std::vector<std::string>& warnings)>& body);

 private:
  void Done(const std::string& name, bool cached, std::chrono::steady_clock::time_point t0);
  bool force_;
  std::vector<StageStatus>* stages_;
  std::vector<std::string>* warnings_;
  std::ostream* log_;
};

}  // namespace mrloc
