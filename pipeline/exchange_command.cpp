#include "pipeline/exchange_command.h"

#include <algorithm>
#include <cmath>
#include <ostream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "datasets/io/trajectory_io.h"
#include "estimate/common/error.h"

namespace mrloc {
namespace fs = std::filesystem;
namespace {

std::string Q(const fs::path& p) { return "\"" + p.string() + "\""; }

bool IsPoseFile(const fs::path& p) {
  const std::string name = p.filename().string();
  for (const char* not_pose : {".comm.csv", ".rejected.csv"})
    if (name.size() > std::string(not_pose).size() && name.ends_with(not_pose)) return false;
  return p.extension() == ".csv";
}

// The pose files of one INPUT, and the meta.yaml that may give dt.
struct Sources {
  std::vector<fs::path> pose_files;
  std::optional<fs::path> meta;
};
Sources Resolve(const fs::path& input) {
  Sources s;
  std::error_code ec;
  if (fs::is_regular_file(input, ec)) {
    s.pose_files.push_back(input);
    if (fs::exists(input.parent_path() / "meta.yaml", ec)) s.meta = input.parent_path() / "meta.yaml";
    return s;
  }
  if (!fs::is_directory(input, ec)) throw InputError(input, 0, "no such file or directory");
  if (fs::is_directory(input / "estimates", ec)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(input / "estimates"))
      if (e.is_regular_file() && IsPoseFile(e.path())) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    s.pose_files = files;
  }
  for (const fs::path& set : {input / "measurements" / "pose", input}) {
    if (fs::exists(set / "truth.csv", ec)) s.pose_files.push_back(set / "truth.csv");
    if (fs::exists(set / "meta.yaml", ec)) {
      s.meta = set / "meta.yaml";
      break;
    }
  }
  if (s.pose_files.empty())
    throw InputError(input, 0, "no pose files: expected estimates/*.csv, measurements/pose/truth.csv or truth.csv");
  return s;
}

std::optional<double> MetaDt(const fs::path& meta) {
  YAML::Node y;
  try {
    y = YAML::LoadFile(meta.string());
  } catch (const YAML::Exception& e) {
    throw InputError(meta, e.mark.line + 1, e.msg);
  }
  if (!y.IsMap() || !y["dt"]) return std::nullopt;
  double dt = 0;
  try {
    dt = y["dt"].as<double>();
  } catch (const YAML::Exception&) {
    throw InputError(meta, y["dt"].Mark().line + 1, "dt is not a number");
  }
  if (!(dt > 0) || !std::isfinite(dt)) throw InputError(meta, y["dt"].Mark().line + 1, "dt must be positive");
  return dt;
}

fs::path MeasurementDir(const fs::path& input) {
  std::error_code ec;
  if (fs::exists(input / "initial.csv", ec)) return input;
  if (fs::exists(input / "measurements" / "pose" / "initial.csv", ec)) return input / "measurements" / "pose";
  throw InputError(input, 0, "not a measurement set (no initial.csv) nor a process output (measurements/pose)");
}

std::string CountsYaml(const std::map<std::string, long>& counts) {
  std::string s = "{";
  for (const auto& [k, n] : counts) s += (s.size() > 1 ? ", " : "") + ("\"" + k + "\": ") + std::to_string(n);
  return s + "}";
}

}  // namespace

ExportReport RunExport(const ExportRequest& request, const CommandIo& io) {
  const std::string& f = request.format;
  if (f != "tum" && f != "kitti" && f != "g2o") throw UsageError("export: --format must be tum, kitti or g2o");
  if (request.inputs.empty()) throw UsageError("export: no INPUT");
  if (request.dt && (!(*request.dt > 0) || !std::isfinite(*request.dt))) throw UsageError("export: --dt must be > 0");
  ExportReport report;
  std::ostringstream files;
  if (f == "g2o") {
    if (request.inputs.size() != 1) throw UsageError("export --format g2o: exactly one INPUT");
    const fs::path dir = MeasurementDir(request.inputs.front());
    const G2oExport g = FormatG2o(ReadMeasurementSet(dir));
    for (const auto& [name, text] : {std::pair{"graph.g2o", &g.text}, std::pair{"graph_ids.csv", &g.ids_csv}}) {
      WriteFileAtomic(request.out / name, *text);
      report.written.push_back(request.out / name);
    }
    report.skipped = g.skipped;
    report.prior_covariance_dropped = g.prior_covariance_dropped;
    files << "set: " << Q(dir) << "\nvertices: " << g.vertices << "\nedges: " << g.edges
          << "\nskipped_rows: " << CountsYaml(g.skipped) << "  # rows of other types have no g2o edge\n"
          << "prior_covariance_dropped: " << (g.prior_covariance_dropped ? "true" : "false")
          << "  # FIX carries no covariance\n";
    if (io.log) {
      for (const auto& [what, n] : g.skipped) *io.log << "mrloc export: " << n << " " << what << " rows have no g2o edge\n";
      if (g.prior_covariance_dropped) *io.log << "mrloc export: initial.csv's covariances are not carried (FIX)\n";
    }
  } else {
    std::vector<Sources> sources;
    for (const auto& in : request.inputs) sources.push_back(Resolve(in));
    report.dt_source = "none: timestamps are steps";
    if (request.dt) {
      report.dt = *request.dt;
      report.dt_source = "--dt";
    } else if (f == "tum") {
      for (const auto& s : sources)
        if (s.meta)
          if (const auto dt = MetaDt(*s.meta)) {
            report.dt = *dt;
            report.dt_source = s.meta->string();
            break;
          }
    }
    if (f == "tum" && report.dt_source.starts_with("none") && io.log)
      *io.log << "mrloc export: no dt (--dt or a meta.yaml): TUM timestamps are the steps k\n";
    std::set<fs::path> names;
    files << "files:\n";
    for (const auto& s : sources)
      for (const auto& file : s.pose_files) {
        const PoseTable poses = ReadPoseTable(file);
        std::set<int> robots;
        for (const auto& [id, T] : poses) robots.insert(id.robot);
        for (const int robot : robots) {
          const fs::path out = request.out / (file.stem().string() + "_robot" + std::to_string(robot) + ".txt");
          if (!names.insert(out).second)
            throw UsageError("export: two inputs would both write " + out.string() + " (same file name)");
          WriteFileAtomic(out, f == "tum" ? FormatTum(poses, robot, report.dt) : FormatKitti(poses, robot));
          report.written.push_back(out);
          files << "  - {from: " << Q(file) << ", robot: " << robot << ", file: " << Q(out.filename()) << "}\n";
        }
      }
  }
  std::ostringstream y;
  y << "# mrloc export: the values in effect (docs/formats.md §10)\nformat: " << f << "\ninputs: [";
  for (std::size_t i = 0; i < request.inputs.size(); ++i) y << (i ? ", " : "") << Q(request.inputs[i]);
  y << "]\n";
  if (f == "tum") y << "dt: " << FormatDouble(report.dt) << "  # from " << report.dt_source << "\n";
  y << files.str();
  WriteFileAtomic(request.out / "export.yaml", y.str());
  return report;
}

ImportG2oReport RunImportG2o(const ImportG2oRequest& request) {
  const G2oGraph graph = ReadG2o(request.file, request.read);
  const G2oImport imp = G2oToMeasurementSet(graph, request.import);
  ImportG2oReport report;
  report.dim = graph.dim;
  report.vertices = static_cast<long>(graph.vertices.size());
  report.edges = static_cast<long>(graph.edges.size());
  report.anchors = imp.anchors;
  report.other = graph.other;
  MeasurementSet set = imp.set;
  std::ostringstream y;
  y << "# mrloc import g2o: a pose graph as a measurement set at k = 0 (docs/formats.md §10)\n"
    << "robots: " << imp.ids.size() << "\nsteps: 1\nsource: " << Q(request.file) << "\ndimension: " << graph.dim
    << "\nedges: " << graph.edges.size() << "\nanchors: [";
  for (std::size_t i = 0; i < imp.anchors.size(); ++i) y << (i ? ", " : "") << imp.anchors[i];
  y << "]  # FIX ids, else the first vertex\n"
    << "anchor_sigma: " << FormatDouble(request.import.anchor_sigma) << "  # m, rad\n"
    << "free_sigma: " << FormatDouble(request.import.free_sigma) << "  # m, rad: every other vertex's prior\n";
  if (graph.dim == 2) y << "planar_sigma: " << FormatDouble(request.read.planar_sigma) << "  # m, rad: z, roll, pitch\n";
  y << "other_tags: " << CountsYaml(graph.other) << "  # lines not converted\n"
    << "g2o_ids: [";  // robot r is g2o_ids[r - 1]
  for (std::size_t i = 0; i < imp.ids.size(); ++i) y << (i ? ", " : "") << imp.ids[i];
  y << "]  # robot r is vertex g2o_ids[r - 1]\n";
  set.meta_yaml = y.str();
  WriteMeasurementSetAtomic(request.out, set);
  return report;
}

}  // namespace mrloc
