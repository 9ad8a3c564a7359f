#include "calib/camera_io.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "estimate/common/error.h"
#include "estimate/common/temporary.h"

namespace mrloc {
namespace fs = std::filesystem;
namespace {

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Files are read with yaml-cpp, not OpenCV's FileStorage: FileStorage 4.6 loops forever on some
// malformed files and throws std::length_error on others (found by tests/fuzz/fuzz_overhead and
// fuzz_camera). OpenCV's first line "%YAML:1.0" is not YAML syntax; it is blanked, which keeps the
// line numbers. Tags such as !!opencv-matrix are ignored.
YAML::Node OpenYaml(const fs::path& path) {
  std::string text = ReadAll(path);
  if (text.rfind("%YAML", 0) == 0) text.replace(0, std::min(text.find('\n'), text.size()), "");
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(path, e.mark.line + 1, "not valid YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(path, 0, std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap()) throw InputError(path, 0, "a calibration file is a map of keys");
  return root;
}

long Line(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

bool Missing(const YAML::Node& n) { return !n.IsDefined() || n.IsNull(); }

double Number(const fs::path& path, const YAML::Node& n, const std::string& key) {
  if (Missing(n)) throw InputError(path, 0, "missing '" + key + "'");
  double v = 0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) throw InputError(path, Line(n), "'" + key + "' must be a number");
  if (!std::isfinite(v)) throw InputError(path, Line(n), "'" + key + "' must be finite");
  return v;
}

int Integer(const fs::path& path, const YAML::Node& n, const std::string& key) {
  const double v = Number(path, n, key);
  if (v != std::floor(v) || std::abs(v) > 1e9) throw InputError(path, Line(n), "'" + key + "' must be a whole number");
  return static_cast<int>(v);
}

// A matrix written either as !!opencv-matrix or as ROS's {rows, cols, data}.
std::vector<double> Matrix(const fs::path& path, const YAML::Node& n, const std::string& key, int* rows, int* cols) {
  if (Missing(n)) throw InputError(path, 0, "missing '" + key + "'");
  if (!n.IsMap()) throw InputError(path, Line(n), "'" + key + "' must be a matrix with rows, cols and data");
  *rows = Integer(path, n["rows"], key + ".rows");
  *cols = Integer(path, n["cols"], key + ".cols");
  if (*rows < 0 || *cols < 0) throw InputError(path, Line(n), "'" + key + "' must have rows, cols >= 0");
  const YAML::Node d = n["data"];
  if (!d.IsSequence()) throw InputError(path, Line(n), "'" + key + ".data' must be a list of numbers");
  std::vector<double> v;
  for (const auto& x : d) v.push_back(Number(path, x, key + ".data"));
  if (static_cast<long>(v.size()) != static_cast<long>(*rows) * *cols)
    throw InputError(path, Line(n), "'" + key + "' has " + std::to_string(v.size()) + " numbers for " +
                     std::to_string(*rows) + "x" + std::to_string(*cols));
  return v;
}

SE3 PoseVector(const fs::path& path, const YAML::Node& n, const std::string& key) {
  if (Missing(n)) throw InputError(path, 0, "missing '" + key + "'");
  if (!n.IsSequence() || n.size() != 7)
    throw InputError(path, Line(n), "'" + key + "' must be [x, y, z, qw, qx, qy, qz]");
  double v[7];
  for (std::size_t i = 0; i < 7; ++i) v[i] = Number(path, n[i], key);
  const double norm = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
  // Hand-written files carry 4-digit quaternions: accept 1e-3 and normalise.
  if (!(std::abs(norm - 1.0) <= 1e-3))
    throw InputError(path, Line(n), "'" + key + "': quaternion norm " + std::to_string(norm) + " is not 1");
  return SE3(SO3::FromQuaternion(v[3] / norm, v[4] / norm, v[5] / norm, v[6] / norm), Vec3(v[0], v[1], v[2]));
}

// A string value, or "" when absent; an error when present and not a string.
std::string String(const fs::path& path, const YAML::Node& n, const std::string& key) {
  if (Missing(n)) return "";
  if (!n.IsScalar()) throw InputError(path, Line(n), "'" + key + "' must be a string");
  return n.Scalar();
}

std::string PoseText(const SE3& T) {
  const Eigen::Quaterniond q = T.rotation().ToQuaternion();
  const double s = 1.0;
  std::ostringstream os;
  os.precision(17);
  os << "[ " << T.translation().x() << ", " << T.translation().y() << ", " << T.translation().z() << ", "
     << s * q.w() << ", " << s * q.x() << ", " << s * q.y() << ", " << s * q.z() << " ]";
  return os.str();
}

void WriteAtomic(const fs::path& path, const std::string& text) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  Temporary tmp(path);
  {
    std::ofstream out(tmp.path(), std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) throw InputError(path, 0, "cannot write file");
  }
  tmp.Commit();
}

std::string Quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return out + "\"";
}

}  // namespace

static PinholeCamera ReadCameraFile(const fs::path& path) {
  const YAML::Node f = OpenYaml(path);
  PinholeCamera c;
  c.name = String(path, f["camera_name"], "camera_name");
  c.width = Integer(path, f["image_width"], "image_width");
  c.height = Integer(path, f["image_height"], "image_height");
  int r = 0, k = 0;
  const auto K = Matrix(path, f["camera_matrix"], "camera_matrix", &r, &k);
  if (r != 3 || k != 3)
    throw InputError(path, 0, "camera_matrix is " + std::to_string(r) + "x" + std::to_string(k) + ", expected 3x3");
  if (K[1] != 0 || K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1)
    throw InputError(path, 0, "camera_matrix must be [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  c.fx = K[0]; c.cx = K[2]; c.fy = K[4]; c.cy = K[5];
  const YAML::Node d = f["distortion_coefficients"];
  if (!Missing(d)) {
    c.distortion = Matrix(path, d, "distortion_coefficients", &r, &k);
    if (r != 1 && k != 1)
      throw InputError(path, 0, "distortion_coefficients is " + std::to_string(r) + "x" + std::to_string(k) +
                       ", expected 1xN");
  }
  if (const std::string m = String(path, f["distortion_model"], "distortion_model"); !m.empty()) {
    if (m != "plumb_bob" && m != "rational_polynomial")
      throw InputError(path, 0, "distortion_model '" + m + "' is not supported (plumb_bob, rational_polynomial)");
  }
  const std::string problem = c.Problem();
  if (!problem.empty()) throw InputError(path, 0, problem);
  return c;
}

void WriteCamera(const fs::path& path, const PinholeCamera& c, const CameraFileExtras& x) {
  std::ostringstream os;
  os.precision(17);
  os << "%YAML:1.0\n---\n"
     << "# mrloc camera (OpenCV calibration format; docs/calibration.md). Pixel centres at integers.\n";
  if (!c.name.empty()) os << "camera_name: " << Quoted(c.name) << "\n";
  os << "image_width: " << c.width << "\nimage_height: " << c.height << "\n"
     << "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ " << c.fx << ", 0., " << c.cx
     << ", 0., " << c.fy << ", " << c.cy << ", 0., 0., 1. ]\n";
  os << "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: " << c.distortion.size() << "\n   dt: d\n   data: [ ";
  for (size_t i = 0; i < c.distortion.size(); ++i) os << (i ? ", " : "") << c.distortion[i];
  os << " ]\n";
  if (!x.board.empty()) os << "board: " << Quoted(x.board) << "\n";
  if (x.rms_px >= 0) os << "avg_reprojection_error: " << x.rms_px << "\n";
  if (!x.view_names.empty()) {
    os << "per_view_reprojection_errors:\n";
    for (size_t i = 0; i < x.view_names.size(); ++i)
      os << "   - { view: " << Quoted(x.view_names[i]) << ", rms_px: " << x.view_rms_px[i] << " }\n";
  }
  if (!x.rejected.empty()) {
    os << "rejected_views:\n";
    for (const auto& r : x.rejected) os << "   - " << Quoted(r) << "\n";
  }
  WriteAtomic(path, os.str());
}

static TargetMap ReadTargetMapFile(const fs::path& path) {
  const YAML::Node f = OpenYaml(path);
  TargetMap map;
  if (const std::string fam = String(path, f["family"], "family"); !fam.empty()) map.family = fam;
  const YAML::Node robots = f["robots"];
  if (!robots.IsSequence() || robots.size() == 0) throw InputError(path, Line(robots), "missing 'robots' (a list)");
  for (size_t i = 0; i < robots.size(); ++i) {
    const YAML::Node r = robots[i];
    const std::string where = "robots[" + std::to_string(i) + "]";
    if (!r.IsMap()) throw InputError(path, Line(r), where + " must be a map");
    RobotRig rig;
    rig.robot = Integer(path, r["robot"], where + ".robot");
    if (rig.robot < 0) throw InputError(path, 0, where + ".robot must be >= 0 (0 = the floor)");
    if (map.robots.count(rig.robot)) throw InputError(path, 0, where + ": robot " + std::to_string(rig.robot) + " listed twice");
    if (!Missing(r["T_body_cam"])) {
      rig.has_camera = true;
      rig.T_body_cam = PoseVector(path, r["T_body_cam"], where + ".T_body_cam");
    }
    if (!Missing(r["T_body_target"]))
      rig.T_body_target = PoseVector(path, r["T_body_target"], where + ".T_body_target");
    map.robots[rig.robot] = rig;
    const YAML::Node tags = r["tags"];
    if (Missing(tags)) continue;
    if (!tags.IsSequence()) throw InputError(path, Line(tags), where + ".tags must be a list");
    for (size_t j = 0; j < tags.size(); ++j) {
      const YAML::Node t = tags[j];
      const std::string tw = where + ".tags[" + std::to_string(j) + "]";
      if (!t.IsMap()) throw InputError(path, Line(t), tw + " must be a map");
      TagSpec spec;
      spec.robot = rig.robot;
      spec.id = Integer(path, t["id"], tw + ".id");
      spec.size = Number(path, t["size"], tw + ".size");
      if (!(spec.size > 0)) throw InputError(path, Line(t), tw + ".size must be > 0 (metres)");
      if (!Missing(t["T_target_tag"]))
        spec.T_target_tag = PoseVector(path, t["T_target_tag"], tw + ".T_target_tag");
      if (map.tags.count(spec.id))
        throw InputError(path, 0, tw + ": tag " + std::to_string(spec.id) + " is already on robot " +
                         std::to_string(map.tags[spec.id].robot));
      map.tags[spec.id] = spec;
    }
  }
  return map;
}

void WriteTargetMap(const fs::path& path, const TargetMap& map) {
  std::ostringstream os;
  os.precision(17);
  os << "%YAML:1.0\n---\n# mrloc target map (docs/calibration.md). Poses are [x, y, z, qw, qx, qy, qz].\n"
     << "family: " << map.family << "\nrobots:\n";
  for (const auto& [id, rig] : map.robots) {
    os << "   - robot: " << id << "\n";
    if (rig.has_camera) os << "     T_body_cam: " << PoseText(rig.T_body_cam) << "\n";
    os << "     T_body_target: " << PoseText(rig.T_body_target) << "\n";
    const auto ids = map.TagsOf(id);
    if (ids.empty()) continue;
    os << "     tags:\n";
    for (int t : ids) {
      const TagSpec& s = map.tags.at(t);
      os << "        - { id: " << t << ", size: " << s.size << ", T_target_tag: " << PoseText(s.T_target_tag) << " }\n";
    }
  }
  WriteAtomic(path, os.str());
}

static OverheadCalibration ReadOverheadFile(const fs::path& path) {
  const YAML::Node f = OpenYaml(path);
  OverheadCalibration c;
  c.T_world_cam = PoseVector(path, f["T_world_cam"], "T_world_cam");
  if (!Missing(f["rms_px"])) c.rms_px = Number(path, f["rms_px"], "rms_px");
  return c;
}

void WriteOverhead(const fs::path& path, const OverheadCalibration& c) {
  std::ostringstream os;
  os.precision(17);
  os << "%YAML:1.0\n---\n# mrloc overhead camera pose (docs/calibration.md): overhead-camera points into the\n"
     << "# world (floor) frame, [x, y, z, qw, qx, qy, qz].\n"
     << "T_world_cam: " << PoseText(c.T_world_cam) << "\nrms_px: " << c.rms_px << "\nimages: " << c.images
     << "\nfloor_tags: [ ";
  for (size_t i = 0; i < c.tag_ids.size(); ++i) os << (i ? ", " : "") << c.tag_ids[i];
  os << " ]\n";
  WriteAtomic(path, os.str());
}

// yaml-cpp throws where a file's structure is not what a lookup expects (a key that is a list,
// say): that is bad input, reported as such.
template <class F>
auto WithFileErrors(const fs::path& path, F&& read) {
  try {
    return read(path);
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line >= 0 ? e.mark.line + 1 : 0, std::string("malformed: ") + e.msg);
  }
}

PinholeCamera ReadCamera(const fs::path& path) { return WithFileErrors(path, ReadCameraFile); }
TargetMap ReadTargetMap(const fs::path& path) { return WithFileErrors(path, ReadTargetMapFile); }
OverheadCalibration ReadOverhead(const fs::path& path) { return WithFileErrors(path, ReadOverheadFile); }

}  // namespace mrloc
