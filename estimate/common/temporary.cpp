#include "estimate/common/temporary.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <atomic>
#include <cstdlib>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace mrloc {
namespace {

struct Registry {
  std::mutex mutex;
  std::set<fs::path> live;
  bool closed = false;  // after RemoveOwnTemporaries: the process is exiting
};

Registry& TheRegistry() {
  static Registry* r = new Registry;  // never destroyed: the interrupt thread may use it at exit
  return *r;
}

// The PID of a temporary's name, or -1.
long PidOf(const fs::path& name) {
  const std::string s = name.filename().string();
  const std::size_t dot = s.rfind(".tmp.");
  if (dot == std::string::npos || dot + 5 >= s.size()) return -1;
  long pid = 0;
  for (std::size_t i = dot + 5; i < s.size(); ++i) {
    if (s[i] < '0' || s[i] > '9' || pid > 1'000'000'000) return -1;
    pid = pid * 10 + (s[i] - '0');
  }
  return pid;
}

bool Running(long pid) {
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

}  // namespace

Temporary::Temporary(fs::path target) : target_(std::move(target)) {
  tmp_ = target_;
  tmp_ += ".tmp." + std::to_string(::getpid());
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  if (r.closed) throw std::runtime_error(target_.string() + ": not written: the process is exiting");
  r.live.insert(tmp_);
}

Temporary::~Temporary() {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
  r.live.erase(tmp_);
}

void Temporary::Create(const std::function<void()>& create) {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  if (r.closed) throw std::runtime_error(target_.string() + ": not written: the process is exiting");
  create();
}

void Temporary::Commit() {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);  // an interrupt sees the temporary or the target
  std::error_code ec;
  if (fs::is_directory(tmp_, ec)) fs::remove_all(target_, ec);
  fs::rename(tmp_, target_, ec);
  if (ec) throw std::runtime_error(target_.string() + ": cannot rename into place: " + ec.message());
  committed_ = true;
  r.live.erase(tmp_);
}

bool IsTemporaryName(const fs::path& name) { return PidOf(name) >= 0; }

bool KillAtThisWrite() {
  static const long at = [] {
    const char* v = std::getenv("MRLOC_KILL_AT_WRITE");
    return v ? std::strtol(v, nullptr, 10) : 0L;
  }();
  static std::atomic<long> writes{0};
  return at > 0 && ++writes == at;
}

[[noreturn]] void KillMidWrite() {
  ::kill(::getpid(), SIGKILL);
  std::abort();  // not reached
}

int RemoveOwnTemporaries() {
  Registry& r = TheRegistry();
  r.mutex.lock();  // held until exit: no temporary is created or committed after this
  r.closed = true;
  int n = 0;
  for (const fs::path& p : r.live) {
    std::error_code ec;
    if (fs::remove_all(p, ec) > 0) ++n;
  }
  r.live.clear();
  return n;
}

int RemoveStaleTemporaries(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  std::vector<fs::path> stale;
  {
    Registry& r = TheRegistry();
    std::lock_guard<std::mutex> lock(r.mutex);
    for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      const long pid = PidOf(it->path());
      if (pid < 0) continue;
      // This process's own are stale only if not registered: a killed process of the same PID.
      const bool own = pid == static_cast<long>(::getpid());
      if ((own && !r.live.count(it->path())) || (!own && !Running(pid))) stale.push_back(it->path());
      if (it->is_directory(ec)) it.disable_recursion_pending();
    }
  }
  int n = 0;
  for (const fs::path& p : stale)
    if (fs::remove_all(p, ec) > 0) ++n;
  return n;
}

}  // namespace mrloc
