#include "tests/fuzz/fuzz_util.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <typeinfo>

#include "estimate/common/error.h"
#include "estimate/lie/se3.h"

namespace fs = std::filesystem;

namespace mrloc::fuzz {
namespace {

[[noreturn]] void Finding(std::string_view what) {
  std::fprintf(stderr, "mrloc fuzz finding: %.*s\n", static_cast<int>(what.size()), what.data());
  std::abort();
}

fs::path ScratchRoot() {
  static const fs::path root = [] {
    std::error_code ec;
    fs::path base = fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm")
                    : std::getenv("TMPDIR")            ? fs::path(std::getenv("TMPDIR"))
                                                       : fs::path("/tmp");
    return base / ("mrloc_fuzz." + std::to_string(::getpid()));
  }();
  return root;
}

void WriteFile(const fs::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) Finding("cannot write the scratch file " + path.string());
}

// The start of the first line at or after `pos` that begins "@@ ", or in.size().
std::size_t NextHeader(std::string_view in, std::size_t pos) {
  while (pos < in.size() && in.compare(pos, 3, "@@ ") != 0) {
    const std::size_t nl = in.find('\n', pos);
    pos = nl == std::string_view::npos ? in.size() : nl + 1;
  }
  return pos;
}

}  // namespace

fs::path FreshScratch() {
  const fs::path dir = ScratchRoot();
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  return dir;
}

fs::path WriteOne(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const fs::path path = FreshScratch() / name;
  WriteFile(path, std::string_view(reinterpret_cast<const char*>(data), size));
  return path;
}

fs::path WriteArchive(const std::uint8_t* data, std::size_t size, const std::vector<std::string>& allowed) {
  const fs::path dir = FreshScratch();
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  for (std::size_t pos = NextHeader(in, 0); pos < in.size();) {
    const std::size_t name_end = std::min(in.find('\n', pos), in.size());
    const std::string name(in.substr(pos + 3, name_end - pos - 3));
    const std::size_t body = std::min(name_end + 1, in.size());
    const std::size_t next = NextHeader(in, body);
    for (const std::string& a : allowed)
      if (a == name) {
        const fs::path path = dir / a;
        if (path.has_parent_path()) fs::create_directories(path.parent_path());
        WriteFile(path, in.substr(body, next - body));
      }
    pos = next;
  }
  return dir;
}

void Require(bool ok, std::string_view what) {
  if (!ok) Finding(what);
}

void RequireFinite(std::string_view text, std::string_view what) {
  // Whole tokens only, as mrloc's writers print a non-finite double (std::to_chars, YAML): a word
  // such as "info" in a name is not a number.
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t j = i;
    while (j < text.size() && std::string_view(" \t\n\r,:[]{}\"").find(text[j]) == std::string_view::npos) ++j;
    std::string_view token = text.substr(i, j - i);
    if (!token.empty() && (token[0] == '-' || token[0] == '+')) token.remove_prefix(1);
    if (!token.empty() && token[0] == '.') token.remove_prefix(1);
    for (std::string_view bad : {"nan", "NaN", "NAN", "inf", "Inf", "INF", "infinity"})
      if (token == bad) Finding(std::string(what) + " holds '" + std::string(bad) + "':\n" + std::string(text.substr(0, 2000)));
    i = j + 1;
  }
}

void RequirePose(const SE3& T, std::string_view what) {
  const Mat3& R = T.rotation().matrix();
  if (!T.translation().allFinite() || !R.allFinite() || (R * R.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-9 ||
      std::abs(R.determinant() - 1) > 1e-9)
    Finding(std::string(what) + ": a pose that is not finite or not a rotation");
}

void Run(void (*f)(const std::uint8_t*, std::size_t), const std::uint8_t* data, std::size_t size) {
  try {
    f(data, size);
  } catch (const UserError&) {
    // The typed input error: the reader's one allowed failure.
  } catch (const std::exception& e) {
    Finding(std::string("uncaught ") + typeid(e).name() + ": " + e.what());
  } catch (...) {
    Finding("uncaught non-std exception");
  }
}

}  // namespace mrloc::fuzz
