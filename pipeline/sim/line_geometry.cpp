#include "sim/line_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "geometry/so3.h"
#include "sim/random.h"

namespace metroloc::sim {
namespace {

using geometry::hat;
using geometry::rotX;
using geometry::rotY;
using geometry::rotZ;

// 5-point Gauss-Legendre on [a, b].
template <class F>
double gauss5(F f, double a, double b) {
  static const double x[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640, 0.9061798459386640};
  static const double w[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665, 0.2369268850561891,
                              0.2369268850561891};
  const double m = 0.5 * (a + b), h = 0.5 * (b - a);
  double sum = 0;
  for (int i = 0; i < 5; ++i) sum += w[i] * f(m + h * x[i]);
  return sum * h;
}

// Quintic smoothstep S(u) = 10u^3 - 15u^4 + 6u^5 on [0, 1], its derivatives and its integral:
// a blend whose first and second derivatives vanish at both ends.
struct Blend { double S, dS, d2S, d3S, I; };
Blend blend(double u) {
  u = std::clamp(u, 0.0, 1.0);
  const double u2 = u * u, u3 = u2 * u;
  return {u3 * (10 - 15 * u + 6 * u2), 30 * u2 * (1 - 2 * u + u2), 60 * u * (1 - 3 * u + 2 * u2),
          60 * (1 - 6 * u + 6 * u2), u2 * u2 * (2.5 - 3 * u + u2)};
}

std::size_t segmentOf(const std::vector<double>& starts, double s) {
  auto it = std::upper_bound(starts.begin(), starts.end(), s);
  if (it == starts.begin()) return 0;
  return std::min<std::size_t>(static_cast<std::size_t>(it - starts.begin()) - 1, starts.size() - 2);
}

}  // namespace

LineGeometry::LineGeometry(const LineSpec& spec) : spec_(spec) {
  if (spec_.horizontal.empty()) throw std::invalid_argument("line: the horizontal alignment has no element");
  // Curvature and cant at the start and end of each element.
  const std::size_t n = spec_.horizontal.size();
  std::vector<double> kIn(n), kOut(n), cIn(n), cOut(n);
  auto arcK = [](const AlignmentElement& e) { return (e.left ? 1.0 : -1.0) / e.radius_m; };
  for (std::size_t i = 0; i < n; ++i) {
    const auto& e = spec_.horizontal[i];
    if (e.length_m <= 0) throw std::invalid_argument("line: element " + std::to_string(i) + " has no length");
    if (e.type == AlignmentElement::Type::Arc) {
      if (e.radius_m <= 0) throw std::invalid_argument("line: arc " + std::to_string(i) + " needs radius_m > 0");
      if (e.cant_m < 0 || e.cant_m >= spec_.rail_spacing_m)
        throw std::invalid_argument("line: arc " + std::to_string(i) + " cant_m out of range");
      kIn[i] = kOut[i] = arcK(e);
      cIn[i] = cOut[i] = (e.left ? 1.0 : -1.0) * std::asin(e.cant_m / spec_.rail_spacing_m);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {  // clothoids ramp between their neighbours
    if (spec_.horizontal[i].type != AlignmentElement::Type::Clothoid) continue;
    kIn[i] = i > 0 ? kOut[i - 1] : 0.0;
    cIn[i] = i > 0 ? cOut[i - 1] : 0.0;
    kOut[i] = i + 1 < n ? kIn[i + 1] : 0.0;
    cOut[i] = i + 1 < n ? cIn[i + 1] : 0.0;
  }
  // Knots: each element contributes its start; values are taken per segment (start value, slope).
  double s = 0, psi = spec_.start_heading_rad;
  for (std::size_t i = 0; i < n; ++i) {
    const double L = spec_.horizontal[i].length_m;
    knotS_.push_back(s);
    knotK_.push_back(kIn[i]);
    knotK_.push_back(kOut[i]);
    knotCant_.push_back(cIn[i]);
    knotCant_.push_back(cOut[i]);
    knotHeading_.push_back(psi);
    psi += 0.5 * (kIn[i] + kOut[i]) * L;
    s += L;
  }
  knotS_.push_back(s);
  length_m_ = s;

  // Plane position on a grid.
  const std::size_t cells = static_cast<std::size_t>(std::ceil(length_m_ / gridStep_m_)) + 1;
  gridX_.assign(cells + 1, 0.0);
  gridY_.assign(cells + 1, 0.0);
  for (std::size_t c = 0; c < cells; ++c) {
    const double a = c * gridStep_m_, b = a + gridStep_m_;
    gridX_[c + 1] = gridX_[c] + gauss5([&](double u) { return std::cos(heading(u)); }, a, b);
    gridY_[c + 1] = gridY_[c] + gauss5([&](double u) { return std::sin(heading(u)); }, a, b);
  }

  // Grade knots (piecewise linear grade), heights at the knots.
  const double Rv = spec_.vertical_curve_radius_m;
  std::vector<GradeSegment> vert = spec_.vertical;
  if (vert.empty()) vert.push_back({length_m_, 0.0});
  double sv = 0;
  gradeS_.push_back(0.0);
  gradeG_.push_back(vert[0].grade);
  for (std::size_t i = 0; i + 1 < vert.size(); ++i) {
    sv += vert[i].length_m;
    const double dg = vert[i + 1].grade - vert[i].grade;
    double half = 0.5 * Rv * std::abs(dg);
    half = std::min({half, 0.45 * vert[i].length_m, 0.45 * vert[i + 1].length_m});
    if (half < 1e-6) continue;
    gradeS_.push_back(sv - half);
    gradeG_.push_back(vert[i].grade);
    gradeS_.push_back(sv + half);
    gradeG_.push_back(vert[i + 1].grade);
  }
  gradeS_.push_back(std::max(sv + vert.back().length_m, length_m_) + 1e6);
  gradeG_.push_back(vert.back().grade);
  gradeZ_.assign(gradeS_.size(), spec_.start_height_m);
  for (std::size_t i = 1; i < gradeS_.size(); ++i)
    gradeZ_[i] = gradeZ_[i - 1] + 0.5 * (gradeG_[i - 1] + gradeG_[i]) * (gradeS_[i] - gradeS_[i - 1]);  // I(1) = 1/2

  // Irregularities: amplitude proportional to wavelength (short waves are small, as measured
  // track spectra fall steeply with wavenumber), total 1-sigma as specified.
  const auto& ir = spec_.irregularity;
  const double amp[3] = {ir.lateral_m, ir.vertical_m, ir.cross_level_rad};
  for (int w = 0; w < 3; ++w) {
    const CounterRng rng(spec_.seed, 0x11ee + w);
    std::vector<Wave> waves;
    double var = 0;
    for (int i = 0; i < ir.components; ++i) {
      const double u = rng.uniform(2 * i);
      const double lambda = ir.min_wavelength_m * std::pow(ir.max_wavelength_m / ir.min_wavelength_m, u);
      waves.push_back({lambda, 2 * M_PI / lambda, 2 * M_PI * rng.uniform(2 * i + 1)});
      var += 0.5 * lambda * lambda;
    }
    const double scale = var > 0 ? amp[w] / std::sqrt(var) : 0.0;
    for (auto& wv : waves) wv.amplitude *= scale;
    waves_[w] = waves;
  }
}

LineGeometry::Curvature LineGeometry::curvature(double s) const {
  const std::size_t i = segmentOf(knotS_, s);
  const double L = knotS_[i + 1] - knotS_[i];
  const double k0 = knotK_[2 * i], k1 = knotK_[2 * i + 1];
  const double dk = (k1 - k0) / L;
  return {k0 + dk * (s - knotS_[i]), dk};
}

double LineGeometry::curvatureAt(double s) const { return curvature(s).k; }

double LineGeometry::heading(double s) const {
  const std::size_t i = segmentOf(knotS_, s);
  const double L = knotS_[i + 1] - knotS_[i];
  const double k0 = knotK_[2 * i], k1 = knotK_[2 * i + 1];
  const double u = s - knotS_[i];
  return knotHeading_[i] + k0 * u + 0.5 * (k1 - k0) / L * u * u;
}

double LineGeometry::minCurveRadius_m() const {
  double r = std::numeric_limits<double>::infinity();
  for (const auto& e : spec_.horizontal)
    if (e.type == AlignmentElement::Type::Arc) r = std::min(r, e.radius_m);
  return r;
}

void LineGeometry::height(double s, double& z, double& dz, double& d2z, double& d3z) const {
  const std::size_t i = segmentOf(gradeS_, s);
  const double L = gradeS_[i + 1] - gradeS_[i];
  const double g0 = gradeG_[i], dg = gradeG_[i + 1] - gradeG_[i];
  const Blend b = blend((s - gradeS_[i]) / L);
  dz = g0 + dg * b.S;
  d2z = dg * b.dS / L;
  d3z = dg * b.d2S / (L * L);
  z = gradeZ_[i] + g0 * (s - gradeS_[i]) + dg * L * b.I;
}

void LineGeometry::cant(double s, double& phi, double& dphi, double& d2phi) const {
  const std::size_t i = segmentOf(knotS_, s);
  const double L = knotS_[i + 1] - knotS_[i];
  const double c0 = knotCant_[2 * i], dc = knotCant_[2 * i + 1] - c0;
  const Blend b = blend((s - knotS_[i]) / L);
  phi = c0 + dc * b.S;
  dphi = dc * b.dS / L;
  d2phi = dc * b.d2S / (L * L);
}

void LineGeometry::irregular(double s, int which, double& v, double& dv, double& d2v) const {
  v = dv = d2v = 0;
  for (const auto& w : waves_[which]) {
    const double a = w.wavenumber * s + w.phase;
    v += w.amplitude * std::sin(a);
    dv += w.amplitude * w.wavenumber * std::cos(a);
    d2v -= w.amplitude * w.wavenumber * w.wavenumber * std::sin(a);
  }
}

TrackKinematics LineGeometry::kinematicsAt(double sIn) const {
  const double s = std::clamp(sIn, 0.0, length_m_);
  const auto [k, dk] = curvature(s);
  const double psi = heading(s);
  // Plane position: from the grid node below s, integrate the heading exactly.
  const std::size_t c = std::min<std::size_t>(static_cast<std::size_t>(s / gridStep_m_), gridX_.size() - 2);
  const double s0 = c * gridStep_m_;
  double x = gridX_[c], y = gridY_[c];
  if (s > s0) {
    x += gauss5([&](double u) { return std::cos(heading(u)); }, s0, s);
    y += gauss5([&](double u) { return std::sin(heading(u)); }, s0, s);
  }
  double z, dz, d2z, d3z;
  height(s, z, dz, d2z, d3z);
  double phi, dphi, d2phi;
  cant(s, phi, dphi, d2phi);
  double ey, dey, d2ey, ez, dez, d2ez, er, der, d2er;
  irregular(s, 0, ey, dey, d2ey);
  irregular(s, 1, ez, dez, d2ez);
  irregular(s, 2, er, der, d2er);
  phi += er;
  dphi += der;
  d2phi += d2er;

  const double cp = std::cos(psi), sp = std::sin(psi);
  const Eigen::Vector3d th(cp, sp, 0.0), nh(-sp, cp, 0.0), ez3 = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d dnh = -k * th, d2nh = -dk * th - k * k * nh;

  TrackKinematics out;
  out.frame.p_world_track = Eigen::Vector3d(x, y, z) + ey * nh + ez * ez3;
  out.dp_ds = Eigen::Vector3d(cp, sp, dz) + dey * nh + ey * dnh + dez * ez3;
  out.d2p_ds2 = Eigen::Vector3d(-sp * k, cp * k, d2z) + d2ey * nh + 2 * dey * dnh + ey * d2nh + d2ez * ez3;

  // Orientation R = Rz(psi) Ry(-theta) Rx(-phi): heading, pitch up the gradient, bank by cant.
  const double theta = std::atan(dz);
  const double q = 1.0 + dz * dz;
  const double dtheta = d2z / q;
  const double d2theta = d3z / q - 2.0 * dz * d2z * d2z / (q * q);
  const Eigen::Matrix3d A = rotZ(psi), B = rotY(-theta), C = rotX(-phi);
  out.frame.R_world_track = A * B * C;
  const Eigen::Matrix3d CtBt = C.transpose() * B.transpose();
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), eyv = Eigen::Vector3d::UnitY();
  out.w = CtBt * (k * ez3) - dtheta * (C.transpose() * eyv) - dphi * ex;
  const Eigen::Matrix3d dCtBt = hat(dphi * ex) * CtBt + C.transpose() * hat(dtheta * eyv) * B.transpose();
  out.dw_ds = dCtBt * (k * ez3) + CtBt * (dk * ez3) - dtheta * (hat(dphi * ex) * C.transpose() * eyv) -
              d2theta * (C.transpose() * eyv) - d2phi * ex;
  out.frame.curvature_1_per_m = k;
  out.frame.grade = dz;
  out.frame.cant_rad = phi;
  return out;
}

}  // namespace metroloc::sim
