// Eigen aliases shared by the Lie-group code and everything built on it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mrloc {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat36 = Eigen::Matrix<double, 3, 6>;

}  // namespace mrloc
