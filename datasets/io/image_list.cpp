#include "datasets/io/image_list.h"

#include <cmath>

#include <opencv2/imgcodecs.hpp>

#include "datasets/io/csv.h"
#include "estimate/common/error.h"

namespace mrloc {
namespace fs = std::filesystem;

std::vector<ImageListRow> ReadImageList(const fs::path& csv) {
  CsvReader r(csv, {"t", "file"});
  std::vector<ImageListRow> rows;
  while (r.Next()) {
    ImageListRow row;
    row.t = r.Double(0);
    if (!std::isfinite(row.t)) throw InputError(csv, r.line(), "t must be finite");
    row.file = std::string(r.Str(1));
    if (row.file.empty()) throw InputError(csv, r.line(), "empty file name");
    row.path = fs::path(row.file).is_absolute() ? fs::path(row.file) : csv.parent_path() / row.file;
    row.line = r.line();
    rows.push_back(row);
  }
  return rows;
}

cv::Mat LoadGrey(const fs::path& p, std::string* why) {
  std::error_code ec;
  if (!fs::exists(p, ec)) {
    *why = "missing";
    return {};
  }
  cv::Mat im;
  try {
    im = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    im.release();
  }
  if (im.empty()) *why = "unreadable";
  return im;
}

}  // namespace mrloc
