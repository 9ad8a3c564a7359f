#include "datasets/io/outlier_io.h"

#include <map>

#include "datasets/io/csv.h"
#include "estimate/common/fields.h"

namespace mrloc {

namespace {
const std::vector<std::string_view> kOutlierHeader = {"line", "k", "observer", "target", "type", "kind"};
}  // namespace

std::vector<OutlierRow> ReadOutliers(const std::filesystem::path& path, const std::vector<InterRobotRow>& rows) {
  std::map<long, const InterRobotRow*> by_line;
  for (const InterRobotRow& r : rows) by_line[r.source_line] = &r;
  CsvReader r(path, kOutlierHeader);
  std::vector<OutlierRow> out;
  while (r.Next()) {
    OutlierRow o;
    o.line = r.Int(0);
    o.k = r.Int(1);
    o.observer = r.Int(2);
    o.target = r.Int(3);
    const auto type = ParseMeasurementType(r.Str(4));
    if (!type) r.Fail("unknown type '" + std::string(r.Str(4)) + "'");
    o.type = *type;
    const auto kind = ParseEnum<OutlierKind>(r.Str(5));
    if (!kind || *kind == OutlierKind::kMixed) {
      r.Fail("kind must be wrong_robot, flip or uniform, not '" + std::string(r.Str(5)) + "'");
    }
    o.kind = *kind;
    if (!out.empty() && o.line <= out.back().line) r.Fail("lines must increase");
    const auto it = by_line.find(o.line);
    if (o.line < 2 || it == by_line.end()) r.Fail("line " + std::to_string(o.line) + " is no row of inter_robot.csv");
    const InterRobotRow& row = *it->second;
    if (row.k != o.k || row.observer != o.observer || row.target != o.target || TypeOf(row.z) != o.type) {
      r.Fail("k, observer, target and type differ from inter_robot.csv line " + std::to_string(o.line));
    }
    out.push_back(o);
  }
  return out;
}

std::string FormatOutliers(const std::vector<OutlierRow>& outliers) {
  std::string out = CsvHeaderLine(kOutlierHeader);
  CsvLineWriter w(&out);
  for (const OutlierRow& o : outliers) {
    w.Int(o.line).Int(o.k).Int(o.observer).Int(o.target).Str(ToString(o.type)).Str(NameOf(o.kind));
    w.End();
  }
  return out;
}

}  // namespace mrloc
