// The temporaries of atomic writes (docs/formats.md §1, "Interruption"): a file or directory is
// written as TARGET.tmp.PID beside its target and renamed into place when whole, so that a reader,
// or a resumed command, sees all of it or none. Every live temporary of this process is
// registered, so that an interrupt (SIGINT, SIGTERM) removes them before the process exits; those
// of a process that was killed (SIGKILL) are removed by the next command that writes there.
#pragma once

#include <filesystem>
#include <functional>

namespace mrloc {

// One temporary: path() is TARGET.tmp.PID, registered until Commit() renames it over the target
// (a directory target is removed first) or the destructor removes it.
class Temporary {
 public:
  explicit Temporary(std::filesystem::path target);
  ~Temporary();
  Temporary(const Temporary&) = delete;
  Temporary& operator=(const Temporary&) = delete;
  const std::filesystem::path& path() const { return tmp_; }
  // Runs `create` (which creates path(), or its parent directories and path()) while no interrupt
  // can remove temporaries, and throws, without running it, once one has: so that no thread
  // re-creates a temporary the interrupt has just removed.
  void Create(const std::function<void()>& create);
  // Renames path() over the target; throws std::runtime_error if that fails.
  void Commit();

 private:
  std::filesystem::path target_, tmp_;
  bool committed_ = false;
};

// Whether `name` is a temporary's: it ends in ".tmp.DIGITS".
bool IsTemporaryName(const std::filesystem::path& name);

// Testing only (tests/pipeline/test_interrupt.cpp): with MRLOC_KILL_AT_WRITE=N in the
// environment, true at the N-th atomic write of the process; the writer then writes half its bytes
// and calls KillMidWrite(), a SIGKILL at the worst moment.
bool KillAtThisWrite();
[[noreturn]] void KillMidWrite();

// Removes every registered temporary of this process and blocks any new one: for the interrupt
// handler, just before the process exits. Returns how many it removed.
int RemoveOwnTemporaries();

// Removes, under `dir` (recursively), the temporaries of processes that are no longer running.
// Returns how many it removed.
int RemoveStaleTemporaries(const std::filesystem::path& dir);

}  // namespace mrloc
