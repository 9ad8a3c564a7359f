#include "datasets/adapters/mrclam_table.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>

#include "datasets/io/csv.h"
#include "estimate/common/error.h"

namespace mrloc::mrclam {

namespace fs = std::filesystem;

int Row::Id(const fs::path& path, std::size_t i) const {
  if (v[i] != std::floor(v[i]) || std::abs(v[i]) > 1e9)
    throw InputError(path, line, "column " + std::to_string(i + 1) + " must be a whole number (a subject or barcode)");
  return static_cast<int>(v[i]);
}

std::vector<Row> ReadTable(const fs::path& path, std::size_t columns, long* truncated) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream lines(text);
  const bool ends_with_newline = !text.empty() && text.back() == '\n';
  std::vector<Row> rows;
  std::string line;
  long n = 0;
  while (std::getline(lines, line)) {
    ++n;
    const bool cut_short = !ends_with_newline && lines.peek() == std::char_traits<char>::eof();
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    Row r;
    r.line = n;
    const char* p = line.c_str();
    char* end = nullptr;
    for (;;) {
      const double x = std::strtod(p, &end);
      if (end == p) break;
      r.v.push_back(x);
      p = end;
    }
    while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
    if (*p != '\0' || r.v.size() < columns) {
      if (cut_short && truncated) {
        ++*truncated;
        break;
      }
      throw InputError(path, n, "expected " + std::to_string(columns) + " numbers separated by whitespace");
    }
    for (double x : r.v)
      if (!std::isfinite(x)) throw InputError(path, n, "values must be finite");
    rows.push_back(r);
  }
  return rows;
}

std::vector<Row> InTimeOrder(const fs::path& file, const std::vector<Row>& rows, double max_fraction, long* dropped,
                             std::vector<std::string>* warnings) {
  std::vector<bool> fwd(rows.size(), true), bwd(rows.size(), true);
  long n_fwd = 0, n_bwd = 0;
  double last = -1e300;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].v[0] < last) { fwd[i] = false; ++n_fwd; }
    else last = rows[i].v[0];
  }
  double next = 1e300;
  for (std::size_t i = rows.size(); i-- > 0;) {
    if (rows[i].v[0] > next) { bwd[i] = false; ++n_bwd; }
    else next = rows[i].v[0];
  }
  const std::vector<bool>& keep = n_bwd < n_fwd ? bwd : fwd;
  const long n = std::min(n_fwd, n_bwd);
  if (static_cast<double>(n) > std::max(2.0, max_fraction * static_cast<double>(rows.size())))
    throw InputError(file, 0, std::to_string(n) + " of " + std::to_string(rows.size()) +
                                  " rows are out of time order, more than the " + FormatDouble(100 * max_fraction) +
                                  " % (max_out_of_order, at least 2 rows) a recording fault explains");
  std::vector<Row> out;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (keep[i]) out.push_back(rows[i]);
    else warnings->push_back(file.string() + ":" + std::to_string(rows[i].line) + ": time " +
                             FormatDouble(rows[i].v[0]) + " s is out of order (row dropped)");
  }
  *dropped += n;
  return out;
}

}  // namespace mrloc::mrclam
