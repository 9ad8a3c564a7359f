#include "datasets/io/csv.h"

#include <cstdio>

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

#include "estimate/common/error.h"

namespace mrloc {

namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

void Split(std::string_view line, std::vector<std::string_view>* cells) {
  cells->clear();
  std::size_t b = 0;
  while (true) {
    const std::size_t e = line.find(',', b);
    cells->push_back(Trim(line.substr(b, e == std::string_view::npos ? line.npos : e - b)));
    if (e == std::string_view::npos) break;
    b = e + 1;
  }
}

bool IsSkippable(std::string_view trimmed) { return trimmed.empty() || trimmed.front() == '#'; }

template <typename Names>
std::string Join(const Names& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ",") + std::string(n);
  return s;
}

}  // namespace

std::string ReadFileToString(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path, 0, "file not found");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, 0, "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, 0, "read error");
  return std::move(ss).str();
}

CsvReader::CsvReader(std::filesystem::path path, std::vector<std::string_view> expected_header)
    : path_(std::move(path)) {
  text_ = ReadFileToString(path_);
  // The header is the first line that is not blank or a comment.
  if (NextLine()) {
    for (auto c : cells_) header_.emplace_back(c);
    bool ok = header_.size() >= expected_header.size();
    for (std::size_t i = 0; ok && i < expected_header.size(); ++i) ok = header_[i] == expected_header[i];
    if (!ok) {
      Fail("wrong header '" + Join(header_) + "', expected '" + Join(expected_header) + "'");
    }
    cells_.clear();
    return;
  }
  throw InputError(path_, 0, "empty file: expected the header '" + Join(expected_header) + "'");
}

bool CsvReader::NextLine() {
  while (pos_ < text_.size()) {
    const std::size_t e = std::min(text_.find('\n', pos_), text_.size());
    std::string_view line(text_.data() + pos_, e - pos_);
    pos_ = e + 1;
    line_ = next_line_++;
    if (IsSkippable(Trim(line))) continue;
    Split(line, &cells_);
    return true;
  }
  return false;
}

bool CsvReader::Next() {
  if (NextLine()) {
    if (cells_.size() != header_.size()) {
      Fail("expected " + std::to_string(header_.size()) + " cells, found " +
           std::to_string(cells_.size()));
    }
    return true;
  }
  return false;
}

std::string_view CsvReader::Cell(std::size_t col) const { return cells_.at(col); }

void CsvReader::Fail(const std::string& what) const { throw InputError(path_, line_, what); }

std::string_view CsvReader::NumberCell(std::size_t col) const {
  std::string_view s = Cell(col);
  if (s.empty()) Fail("column '" + header_[col] + "' is empty");
  if (s.front() == '+') s.remove_prefix(1);
  return s;
}

void CsvReader::FailCell(std::size_t col, const std::string& what) const {
  Fail("column '" + header_[col] + "': '" + std::string(Cell(col)) + "' " + what);
}

template <typename T>
T CsvReader::Parse(std::size_t col, const char* what) const {
  const std::string_view s = NumberCell(col);
  T v{};
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) FailCell(col, what);
  return v;
}

int CsvReader::Int(std::size_t col) const { return Parse<int>(col, "is not a whole number"); }

double CsvReader::Double(std::size_t col) const {
  const double v = Parse<double>(col, "is not a number");
  if (!std::isfinite(v)) FailCell(col, "is not finite");
  return v;
}

std::string CsvHeaderLine(const std::vector<std::string_view>& names) { return Join(names) + "\n"; }

std::string FormatFixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string FormatDouble(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void CsvLineWriter::Sep() {
  if (!first_) out_->push_back(',');
  first_ = false;
}

CsvLineWriter& CsvLineWriter::Int(long v) {
  Sep();
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out_->append(buf, r.ptr);
  return *this;
}

CsvLineWriter& CsvLineWriter::Double(double v) {
  Sep();
  if (v == 0) v = 0;  // no "-0"
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  out_->append(buf, r.ptr);
  return *this;
}

CsvLineWriter& CsvLineWriter::Str(std::string_view s) {
  Sep();
  out_->append(s);
  return *this;
}

CsvLineWriter& CsvLineWriter::Empty() {
  Sep();
  return *this;
}

void CsvLineWriter::End() {
  out_->push_back('\n');
  first_ = true;
}

namespace {
std::filesystem::path WithParent(std::filesystem::path path) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  return path;
}
}  // namespace

AtomicOutputFile::AtomicOutputFile(std::filesystem::path path) : path_(std::move(path)), tmp_(path_) {
  // The parent (which may be a directory temporary) and the file are made where an interrupt
  // cannot have removed them a moment before (Temporary::Create).
  tmp_.Create([&] {
    WithParent(path_);
    out_.open(tmp_.path(), std::ios::binary | std::ios::trunc);
  });
  if (!out_) throw std::runtime_error(path_.string() + ": cannot open for writing");
}

AtomicOutputFile::~AtomicOutputFile() { out_.close(); }  // tmp_ removes an uncommitted temporary

void AtomicOutputFile::Commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok) throw std::runtime_error(path_.string() + ": write failed");
  tmp_.Commit();
}

void WriteFileAtomic(const std::filesystem::path& path, std::string_view content) {
  AtomicOutputFile file(path);
  if (KillAtThisWrite()) {  // testing only (temporary.h)
    file.stream().write(content.data(), static_cast<std::streamsize>(content.size() / 2));
    file.stream().flush();
    KillMidWrite();
  }
  file.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  file.Commit();
}

}  // namespace mrloc
