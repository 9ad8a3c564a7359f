// The tables of MR.CLAM's .dat files (docs/mrclam.md): whitespace-separated numbers, one record
// a line, as the importer (mrclam.cpp) reads them. Internal to datasets/adapters.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace mrloc::mrclam {

// One line of a table: its numbers and its line number.
struct Row {
  std::vector<double> v;
  long line = 0;
  // Cell i as a subject number or barcode: a whole number within ±1e9, else an InputError at the
  // row (a double out of int's range would be undefined behaviour to convert).
  int Id(const std::filesystem::path& path, std::size_t i) const;
};

// Whitespace-separated numbers; '#' lines and blank lines skipped. A malformed last line with no
// newline after it is a file cut short while recording: it is dropped and counted in *truncated.
// Any other malformed line, and a number that is not finite, is an InputError at its line.
std::vector<Row> ReadTable(const std::filesystem::path& path, std::size_t columns, long* truncated = nullptr);

// The rows of a recorded stream in time order. A row whose time steps back is a recording fault
// (some MR.CLAM files start with a row later than the next ones): the fewer of the rows that a
// forward pass (drop rows earlier than the last kept) or a backward pass (drop rows later than
// the next kept) leaves out are dropped, counted in *dropped, and named by FILE:LINE in
// *warnings. More than `max_fraction` of the rows (and more than 2) out of order is an InputError.
std::vector<Row> InTimeOrder(const std::filesystem::path& file, const std::vector<Row>& rows, double max_fraction,
                             long* dropped, std::vector<std::string>* warnings);

}  // namespace mrloc::mrclam
