#pragma once
// Value types shared by the whole solver: fixed-size Eigen vectors (no heap, inlined).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tilth::solver {
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
inline constexpr double kPi = 3.14159265358979323846;
}  // namespace tilth::solver
