// CSV as in docs/formats.md §1: comma separated, one header line whose first names must be
// exactly the expected ones (extra trailing columns allowed), '#' comment lines, empty unused
// cells. Every problem is an InputError "FILE:LINE: what is wrong".
#pragma once

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "estimate/common/temporary.h"

namespace mrloc {

class CsvReader {
 public:
  // Reads the whole file and checks the header. Throws InputError if the file is missing,
  // unreadable, empty or has the wrong header.
  CsvReader(std::filesystem::path path, std::vector<std::string_view> expected_header);

  // Advances to the next data row (skipping blank and comment lines); false at the end.
  bool Next();

  // 1-based line number of the current row.
  long line() const { return line_; }
  const std::filesystem::path& path() const { return path_; }
  // Every column name of the header, the expected ones first.
  const std::vector<std::string>& header() const { return header_; }
  std::size_t num_cells() const { return cells_.size(); }

  bool Empty(std::size_t col) const { return Cell(col).empty(); }
  std::string_view Str(std::size_t col) const { return Cell(col); }
  // A whole number; error naming the column otherwise.
  int Int(std::size_t col) const;
  // A finite number (NaN and inf are errors); the cell must be filled.
  double Double(std::size_t col) const;

  // Throws InputError at the current line.
  [[noreturn]] void Fail(const std::string& what) const;

 private:
  std::string_view Cell(std::size_t col) const;
  // The cell of a number: non-empty, without a leading '+'.
  std::string_view NumberCell(std::size_t col) const;
  [[noreturn]] void FailCell(std::size_t col, const std::string& what) const;
  template <typename T>
  T Parse(std::size_t col, const char* what) const;

  std::filesystem::path path_;
  std::vector<std::string> header_;
  std::string text_;
  // Splits the next line that is not blank or a comment into cells_; false at the end.
  bool NextLine();
  std::size_t pos_ = 0;
  long next_line_ = 1;
  long line_ = 0;
  std::vector<std::string_view> cells_;
};

// "a,b,c\n": the header line of a CSV file with these column names.
std::string CsvHeaderLine(const std::vector<std::string_view>& names);

// The shortest decimal form that reads back as the same double ("0.2", not "0.20000000000000001").
std::string FormatDouble(double v);
// v with `digits` decimals ("0.050"), for messages.
std::string FormatFixed(double v, int digits);

// Appends numbers so that they round-trip (shortest representation, like %.17g but shorter).
class CsvLineWriter {
 public:
  explicit CsvLineWriter(std::string* out) : out_(out) {}
  CsvLineWriter& Int(long v);
  CsvLineWriter& Double(double v);
  CsvLineWriter& Str(std::string_view s);
  CsvLineWriter& Empty();
  void End();

 private:
  void Sep();
  std::string* out_;
  bool first_ = true;
};

// Writes `content` to `path.tmp.PID` and renames it over `path`, so readers never see a partial
// file. Creates missing parent directories. Throws std::runtime_error on I/O failure.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view content);

// A file written through a stream to `path.tmp.PID` and renamed over `path` by Commit(); if
// Commit() is never reached (an exception, an interrupt), the temporary is removed and `path` is
// untouched. For outputs too large to build in memory.
class AtomicOutputFile {
 public:
  explicit AtomicOutputFile(std::filesystem::path path);
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;
  std::ostream& stream() { return out_; }
  void Commit();

 private:
  std::filesystem::path path_;
  Temporary tmp_;
  std::ofstream out_;
};

// The whole file; InputError(path, 0, ...) if it cannot be read.
std::string ReadFileToString(const std::filesystem::path& path);

}  // namespace mrloc
