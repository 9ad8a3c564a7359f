#include "calib/camera_io.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <opencv2/core.hpp>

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

// OpenCV's YAML reader insists on a "%YAML" first line, which ROS files lack.
cv::FileStorage OpenYaml(const fs::path& path) {
  std::string text = ReadAll(path);
  if (text.rfind("%YAML", 0) != 0) text = "%YAML:1.0\n" + text;
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) throw InputError(path, 0, "not a YAML file");
    return fs;
  } catch (const cv::Exception& e) {
    throw InputError(path, 0, "not valid YAML (" + e.err + ")");
  }
}

double Number(const fs::path& path, const cv::FileNode& n, const std::string& key) {
  if (n.empty() || n.isNone()) throw InputError(path, 0, "missing '" + key + "'");
  if (!n.isReal() && !n.isInt()) throw InputError(path, 0, "'" + key + "' must be a number");
  return static_cast<double>(n);
}

// A matrix written either as !!opencv-matrix or as ROS's {rows, cols, data}.
std::vector<double> Matrix(const fs::path& path, const cv::FileNode& n, const std::string& key, int* rows, int* cols) {
  if (n.empty() || n.isNone()) throw InputError(path, 0, "missing '" + key + "'");
  if (!n.isMap()) throw InputError(path, 0, "'" + key + "' must be a matrix with rows, cols and data");
  *rows = static_cast<int>(Number(path, n["rows"], key + ".rows"));
  *cols = static_cast<int>(Number(path, n["cols"], key + ".cols"));
  const cv::FileNode d = n["data"];
  if (!d.isSeq()) throw InputError(path, 0, "'" + key + ".data' must be a list of numbers");
  std::vector<double> v;
  for (const auto& x : d) {
    if (!x.isReal() && !x.isInt()) throw InputError(path, 0, "'" + key + ".data' must be a list of numbers");
    v.push_back(static_cast<double>(x));
  }
  if (static_cast<long>(v.size()) != static_cast<long>(*rows) * *cols)
    throw InputError(path, 0, "'" + key + "' has " + std::to_string(v.size()) + " numbers for " +
                     std::to_string(*rows) + "x" + std::to_string(*cols));
  return v;
}

SE3 PoseVector(const fs::path& path, const cv::FileNode& n, const std::string& key) {
  if (n.empty() || n.isNone()) throw InputError(path, 0, "missing '" + key + "'");
  if (!n.isSeq() || n.size() != 7)
    throw InputError(path, 0, "'" + key + "' must be [x, y, z, qw, qx, qy, qz]");
  double v[7];
  for (int i = 0; i < 7; ++i) {
    if (!n[i].isReal() && !n[i].isInt()) throw InputError(path, 0, "'" + key + "' must hold 7 numbers");
    v[i] = static_cast<double>(n[i]);
  }
  const double norm = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
  // Hand-written files carry 4-digit quaternions: accept 1e-3 and normalise.
  if (!(std::abs(norm - 1.0) <= 1e-3))
    throw InputError(path, 0, "'" + key + "': quaternion norm " + std::to_string(norm) + " is not 1");
  return SE3(SO3::FromQuaternion(v[3] / norm, v[4] / norm, v[5] / norm, v[6] / norm), Vec3(v[0], v[1], v[2]));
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

PinholeCamera ReadCamera(const fs::path& path) {
  cv::FileStorage f = OpenYaml(path);
  PinholeCamera c;
  const cv::FileNode name = f["camera_name"];
  if (name.isString()) c.name = static_cast<std::string>(name);
  c.width = static_cast<int>(Number(path, f["image_width"], "image_width"));
  c.height = static_cast<int>(Number(path, f["image_height"], "image_height"));
  int r = 0, k = 0;
  const auto K = Matrix(path, f["camera_matrix"], "camera_matrix", &r, &k);
  if (r != 3 || k != 3)
    throw InputError(path, 0, "camera_matrix is " + std::to_string(r) + "x" + std::to_string(k) + ", expected 3x3");
  if (K[1] != 0 || K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1)
    throw InputError(path, 0, "camera_matrix must be [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  c.fx = K[0]; c.cx = K[2]; c.fy = K[4]; c.cy = K[5];
  const cv::FileNode d = f["distortion_coefficients"];
  if (!d.empty() && !d.isNone()) {
    c.distortion = Matrix(path, d, "distortion_coefficients", &r, &k);
    if (r != 1 && k != 1)
      throw InputError(path, 0, "distortion_coefficients is " + std::to_string(r) + "x" + std::to_string(k) +
                       ", expected 1xN");
  }
  const cv::FileNode model = f["distortion_model"];
  if (model.isString()) {
    const std::string m = static_cast<std::string>(model);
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

TargetMap ReadTargetMap(const fs::path& path) {
  cv::FileStorage f = OpenYaml(path);
  TargetMap map;
  const cv::FileNode fam = f["family"];
  if (!fam.empty() && !fam.isNone()) {
    if (!fam.isString()) throw InputError(path, 0, "'family' must be a tag family name");
    map.family = static_cast<std::string>(fam);
  }
  const cv::FileNode robots = f["robots"];
  if (!robots.isSeq() || robots.size() == 0) throw InputError(path, 0, "missing 'robots' (a list)");
  for (size_t i = 0; i < robots.size(); ++i) {
    const cv::FileNode r = robots[static_cast<int>(i)];
    const std::string where = "robots[" + std::to_string(i) + "]";
    RobotRig rig;
    rig.robot = static_cast<int>(Number(path, r["robot"], where + ".robot"));
    if (rig.robot < 0) throw InputError(path, 0, where + ".robot must be >= 0 (0 = the floor)");
    if (map.robots.count(rig.robot)) throw InputError(path, 0, where + ": robot " + std::to_string(rig.robot) + " listed twice");
    if (!r["T_body_cam"].empty() && !r["T_body_cam"].isNone()) {
      rig.has_camera = true;
      rig.T_body_cam = PoseVector(path, r["T_body_cam"], where + ".T_body_cam");
    }
    if (!r["T_body_target"].empty() && !r["T_body_target"].isNone())
      rig.T_body_target = PoseVector(path, r["T_body_target"], where + ".T_body_target");
    map.robots[rig.robot] = rig;
    const cv::FileNode tags = r["tags"];
    if (tags.empty() || tags.isNone()) continue;
    if (!tags.isSeq()) throw InputError(path, 0, where + ".tags must be a list");
    for (size_t j = 0; j < tags.size(); ++j) {
      const cv::FileNode t = tags[static_cast<int>(j)];
      const std::string tw = where + ".tags[" + std::to_string(j) + "]";
      TagSpec spec;
      spec.robot = rig.robot;
      spec.id = static_cast<int>(Number(path, t["id"], tw + ".id"));
      spec.size = Number(path, t["size"], tw + ".size");
      if (!(spec.size > 0)) throw InputError(path, 0, tw + ".size must be > 0 (metres)");
      if (!t["T_target_tag"].empty() && !t["T_target_tag"].isNone())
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

OverheadCalibration ReadOverhead(const fs::path& path) {
  cv::FileStorage f = OpenYaml(path);
  OverheadCalibration c;
  c.T_world_cam = PoseVector(path, f["T_world_cam"], "T_world_cam");
  if (!f["rms_px"].empty()) c.rms_px = Number(path, f["rms_px"], "rms_px");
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

}  // namespace mrloc
