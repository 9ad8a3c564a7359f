// The libFuzzer harness shared by the targets of tests/fuzz (docs/testing.md, "Fuzzing"). The
// input becomes one file, or a directory of files, in a scratch directory; the library reader
// runs; and only two outcomes pass: a result, which the target checks for NaN, inf and broken
// invariants, or mrloc's typed input error (UserError: InputError or UsageError). Anything else
// (another exception, a CHECK, a crash, a sanitizer report, a hang) is a finding: the harness
// aborts and libFuzzer saves the input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace mrloc {
class SE3;
}

namespace mrloc::fuzz {

// This process's scratch directory (under /dev/shm when it exists, else TMPDIR or /tmp), emptied.
std::filesystem::path FreshScratch();

// Writes the whole input as SCRATCH/name; returns its path.
std::filesystem::path WriteOne(const std::uint8_t* data, std::size_t size, const std::string& name);

// An archive: the input is files, each begun by a line "@@ NAME" (docs/testing.md, "Fuzzing"). Files whose NAME is not in `allowed` are skipped, so that an input never
// writes outside the scratch directory. Returns the directory.
std::filesystem::path WriteArchive(const std::uint8_t* data, std::size_t size,
                                   const std::vector<std::string>& allowed);

// Aborts with `what` unless `ok`: a result that breaks the reader's promise.
void Require(bool ok, std::string_view what);
// Aborts if `text` (a result written back by mrloc's own writers) holds a NaN or an inf.
void RequireFinite(std::string_view text, std::string_view what);

// Aborts unless T's translation is finite and its rotation a rotation matrix to 1e-9.
void RequirePose(const SE3& T, std::string_view what);

// Runs `f`, returning normally for a result or a UserError, and aborting for anything else.
void Run(void (*f)(const std::uint8_t*, std::size_t), const std::uint8_t* data, std::size_t size);

}  // namespace mrloc::fuzz

// Each target defines its body as MRLOC_FUZZ_TARGET { ... data, size ... }.
#define MRLOC_FUZZ_TARGET                                                                  \
  static void FuzzBody(const std::uint8_t* data, std::size_t size);                       \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {     \
    mrloc::fuzz::Run(&FuzzBody, data, size);                                               \
    return 0;                                                                              \
  }                                                                                        \
  static void FuzzBody(const std::uint8_t* data, std::size_t size)
