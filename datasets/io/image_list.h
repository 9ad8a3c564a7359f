// Image lists (docs/run-format.md §Images): CSV with header t,file, file names relative to the
// list's folder; and the one way mrloc loads an image.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace mrloc {

// One row of an image list.
struct ImageListRow {
  double t = 0;
  std::string file;             // as written
  std::filesystem::path path;   // resolved
  long line = 0;
};
// Reads an image list; malformed rows are InputError FILE:LINE. Files are not opened.
std::vector<ImageListRow> ReadImageList(const std::filesystem::path& csv);

// Reads an image as 8-bit grey; empty on failure, with the reason ("missing", "unreadable") in *why.
cv::Mat LoadGrey(const std::filesystem::path& path, std::string* why);

}  // namespace mrloc
