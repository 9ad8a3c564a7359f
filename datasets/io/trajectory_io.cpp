#include "datasets/io/trajectory_io.h"

#include <cstdio>

#include "datasets/io/csv.h"

namespace mrloc {

std::string FormatTum(const PoseTable& poses, int robot, double dt) {
  std::string out;
  for (const auto& [id, T] : poses) {
    if (id.robot != robot) continue;
    if (out.empty()) out = "# timestamp tx ty tz qx qy qz qw\n";
    char stamp[64];
    std::snprintf(stamp, sizeof stamp, "%.6f", static_cast<double>(id.k) * dt);
    const Eigen::Quaterniond q = T.rotation().ToQuaternion();
    out += stamp;
    for (const double v : {T.translation().x(), T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(), q.w()})
      out += ' ' + FormatDouble(v);
    out += '\n';
  }
  return out;
}

std::string FormatKitti(const PoseTable& poses, int robot) {
  std::string out;
  for (const auto& [id, T] : poses) {
    if (id.robot != robot) continue;
    const Mat3& R = T.rotation().matrix();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) out += (r + c == 0 ? "" : " ") + FormatDouble(R(r, c));
      out += ' ' + FormatDouble(T.translation()(r));
    }
    out += '\n';
  }
  return out;
}

}  // namespace mrloc
