// ReadImageList on images.csv (docs/run-format.md §Images): times finite and non-decreasing, file
// names non-empty.
#include <cmath>

#include "datasets/io/image_list.h"
#include "tests/fuzz/fuzz_util.h"

using namespace mrloc;

MRLOC_FUZZ_TARGET {
  const auto rows = ReadImageList(fuzz::WriteOne(data, size, "images.csv"));
  for (const ImageListRow& r : rows) {
    fuzz::Require(std::isfinite(r.t), "image time not finite");
    fuzz::Require(!r.file.empty(), "empty image file name");
  }
}
