#include "ik6r/wire/pose_convert.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <sstream>

#include "ik6r/forward.hpp"
#include "ik6r/jacobian.hpp"

namespace ik6r::server {
namespace {

Eigen::Matrix3d toEigen(const Mat3<double>& R) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = R.m[i][j];
  return m;
}
Mat3<double> fromEigen(const Eigen::Matrix3d& m) {
  Mat3<double> R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R.m[i][j] = m(i, j);
  return R;
}
std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace

PoseCheck checkQuaternion(const Quaternion& q) {
  if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w))
    return {PoseInput::quaternion, "quaternion components must be finite numbers"};
  const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (std::fabs(n - 1.0) > kQuaternionNormTolerance)
    return {PoseInput::quaternion,
            "quaternion norm " + num(n) + " is not 1 (tolerance " + num(kQuaternionNormTolerance) + ")"};
  return {};
}

PoseCheck checkRotation(const Mat3<double>& R) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (!std::isfinite(R.m[i][j])) return {PoseInput::matrix, "rotation matrix entries must be finite numbers"};
  const Eigen::Matrix3d m = toEigen(R);
  const double ortho = (m.transpose() * m - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (ortho > kRotationTolerance)
    return {PoseInput::matrix,
            "rotation matrix is not orthonormal: max |R^T R - I| = " + num(ortho) + " > " + num(kRotationTolerance)};
  if (m.determinant() <= 0)
    return {PoseInput::matrix, "rotation matrix is a reflection (det R = " + num(m.determinant()) + ", must be +1)"};
  return {};
}

Slot<double> slotOf(const BasicArm<double>& arm, const Joints<double>& q) noexcept {
  Options<double> o;
  o.check_limits = false;
  const Nearest<double> self = nearestOf(inverse(arm, forward(arm, q), q, o), q);
  if (self.index >= 0) return self.solution;
  Slot<double> none{};
  none.distance.shoulder = none.distance.elbow = none.distance.wrist = 1e9;
  return none;
}

Mat3<double> nearestRotation(const Mat3<double>& R) noexcept {
  const Eigen::Matrix3d m = toEigen(R);
  if ((m.transpose() * m - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= kRotationExact) return R;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU();
  // det R > 0 was checked, so U V^T is a rotation; the sign fix keeps it one even at the edge.
  if ((u * svd.matrixV().transpose()).determinant() < 0) u.col(2) = -u.col(2);
  return fromEigen(u * svd.matrixV().transpose());
}

Mat3<double> toRotation(const Quaternion& q) noexcept { return rotationOf(q); }
Mat3<double> toRotation(const Rpy& r) noexcept { return rotationOf(r); }
Quaternion toQuaternion(const Mat3<double>& R) noexcept { return quaternionOf(R); }
Rpy toRpy(const Mat3<double>& R) noexcept { return rpyOf(R); }

Manipulability manipulability(const BasicArm<double>& arm, const Joints<double>& q) noexcept {
  const Jacobian<double> jac = jacobian(arm, q);
  Eigen::Matrix<double, 6, 6> J;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) J(r, c) = jac.m[r][c];
  Manipulability m;
  const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(J);
  const auto& s = svd.singularValues();
  double prod = 1.0;
  for (int i = 0; i < 6; ++i) prod *= s(i);
  m.yoshikawa = prod;
  m.condition = s(5) > 0 ? s(0) / s(5) : std::numeric_limits<double>::infinity();
  return m;
}

}  // namespace ik6r::server
