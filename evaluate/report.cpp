#include "evaluate/report.h"

#include <sstream>

#include "datasets/io/csv.h"

namespace mrloc {

std::string FormatRunReport(const RunReport& r) {
  std::ostringstream out;
  out << "# mrloc process: " << r.name << "\n\n"
      << "Run `" << r.run_dir << "`: " << r.robots << " robots, " << r.steps << " steps of " << FormatDouble(r.dt)
      << " s, " << r.inter_robot_rows << " inter-robot measurements, "
      << (r.landmark_rows ? std::to_string(r.landmark_rows) + " landmark measurements, " : std::string())
      << r.truth_rows << " ground-truth poses (" << r.truth_source << ").\n\n"
      << "Position errors against ground truth (final step and mean over steps):\n\n"
      << r.error_table << "\n![paths of robot " << r.plot_robot << "](paths.png)\n\n";
  out << "## Warnings (" << r.warnings.size() << ")\n\n";
  if (r.warnings.empty()) out << "None.\n";
  for (const auto& w : r.warnings) out << "- " << w << "\n";
  out << "\n## Stages\n\n";
  for (const auto& s : r.stages) out << "- " << s.name << (s.cached ? " (cached)" : "") << "\n";
  out << "\nThe values in effect are in `process.yaml`; per-step errors in `errors.csv`.\n";
  return out.str();
}

}  // namespace mrloc
