#include "nodes/register/affine_model.h"

#include <Eigen/Dense>
#include <cmath>

#include "framework/error.h"

namespace mf::nodes::registration {

AffineKind affine_kind_from_name(const std::string& name) {
  if (name == "rigid") return AffineKind::Rigid;
  if (name == "similarity") return AffineKind::Similarity;
  if (name == "affine") return AffineKind::Affine;
  throw Error("unknown transform kind '" + name + "'", "use rigid, similarity or affine");
}

int AffineModel::parameter_count() const {
  switch (kind) {
    case AffineKind::Rigid: return 6;
    case AffineKind::Similarity: return 7;
    case AffineKind::Affine: return 12;
  }
  return 0;
}

namespace {

Eigen::Matrix3d rotation_of(double wx, double wy, double wz) {
  const Eigen::Vector3d w(wx, wy, wz);
  const double angle = w.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

}  // namespace

std::array<double, 12> AffineModel::matrix(const std::vector<double>& p) const {
  Eigen::Matrix3d a;
  if (kind == AffineKind::Affine) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) a(r, c) = (r == c ? 1.0 : 0.0) + p[3 + 3 * r + c];
  } else {
    a = rotation_of(p[3], p[4], p[5]);
    if (kind == AffineKind::Similarity) a *= std::exp(p[6]);
  }
  const Eigen::Vector3d c(centre[0], centre[1], centre[2]);
  const Eigen::Vector3d b = c - a * c + Eigen::Vector3d(p[0], p[1], p[2]);
  std::array<double, 12> m;
  for (int r = 0; r < 3; ++r) {
    for (int col = 0; col < 3; ++col) m[4 * r + col] = a(r, col);
    m[4 * r + 3] = b[r];
  }
  return m;
}

std::vector<std::array<double, 12>> AffineModel::derivatives(const std::vector<double>& p) const {
  std::vector<std::array<double, 12>> d(p.size());
  const double h = 1e-6;
  for (std::size_t k = 0; k < p.size(); ++k) {
    auto plus = p, minus = p;
    plus[k] += h, minus[k] -= h;
    const auto mp = matrix(plus), mm = matrix(minus);
    for (int e = 0; e < 12; ++e) d[k][e] = (mp[e] - mm[e]) / (2 * h);
  }
  return d;
}

std::vector<double> AffineModel::unit_steps(double radius_mm) const {
  std::vector<double> s(static_cast<std::size_t>(parameter_count()), 1.0 / radius_mm);
  s[0] = s[1] = s[2] = 1.0;  // translations are in mm already
  return s;
}

std::vector<double> AffineModel::parameters_of(const std::array<double, 9>& a, const std::array<double, 3>& t) const {
  std::vector<double> p(static_cast<std::size_t>(parameter_count()), 0.0);
  p[0] = t[0], p[1] = t[1], p[2] = t[2];
  if (kind == AffineKind::Affine) {
    for (int e = 0; e < 9; ++e) p[3 + e] = a[e] - (e % 4 == 0 ? 1.0 : 0.0);
  } else {
    Eigen::Matrix3d m;
    for (int e = 0; e < 9; ++e) m(e / 3, e % 3) = a[e];
    const Eigen::AngleAxisd aa(m);
    const Eigen::Vector3d w = aa.angle() * aa.axis();
    p[3] = w[0], p[4] = w[1], p[5] = w[2];
  }
  return p;
}

std::array<double, 16> homogeneous(const std::array<double, 12>& m) {
  return {m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8], m[9], m[10], m[11], 0, 0, 0, 1};
}

}  // namespace mf::nodes::registration
