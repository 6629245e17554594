#include "engine/photometry/distribution.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace rad::photometry {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
// Angles closer than this (degrees) are the same grid line.
constexpr double kSameAngle = 1e-6;
// Beam angles are searched on a grid this fine (degrees).
constexpr double kBeamStep = 0.01;

double wrap360(double a) {
  const double w = std::fmod(a, 360.0);
  return w < 0.0 ? w + 360.0 : w;
}

// The C angles (in [0, 360)) that show the same intensity as plane `c` under a symmetry.
std::vector<double> mirrorImages(double c, Symmetry s) {
  switch (s) {
    case Symmetry::bilateral_c0_c180: return {c, 360.0 - c};
    case Symmetry::bilateral_c90_c270: return {c, 180.0 - c};
    case Symmetry::quadrant: return {c, 180.0 - c, 180.0 + c, 360.0 - c};
    case Symmetry::lateral: return {c, -c};
    default: return {c};
  }
}

// Index k with axis[k] ≤ x ≤ axis[k+1], and the fraction along it; nullopt outside the axis.
std::optional<std::pair<size_t, double>> locate(const std::vector<double>& axis, double x) {
  if (axis.size() < 2 || x < axis.front() - kSameAngle || x > axis.back() + kSameAngle) return std::nullopt;
  const auto it = std::upper_bound(axis.begin(), axis.end(), x);
  size_t k = it == axis.begin() ? 0 : static_cast<size_t>(it - axis.begin()) - 1;
  k = std::min(k, axis.size() - 2);
  const double t = std::clamp((x - axis[k]) / (axis[k + 1] - axis[k]), 0.0, 1.0);
  return std::pair{k, t};
}

enum class Weight { one, sine, cosine };

// ∫ hat(x) f(x) dx over [a, b] (radians) for the two linear hats falling from a and rising to b.
std::pair<double, double> hatIntegrals(double a_deg, double b_deg, Weight f) {
  const double a = a_deg * kDeg, b = b_deg * kDeg, h = b - a;
  switch (f) {
    case Weight::one: return {0.5 * h, 0.5 * h};
    case Weight::sine:
      return {(h * std::cos(a) - std::sin(b) + std::sin(a)) / h,
              (std::sin(b) - std::sin(a) - h * std::cos(b)) / h};
    case Weight::cosine:
      return {(-h * std::sin(a) + std::cos(a) - std::cos(b)) / h,
              (h * std::sin(b) + std::cos(b) - std::cos(a)) / h};
  }
  return {0.0, 0.0};
}

}  // namespace

std::string formatName(FileFormat f) {
  switch (f) {
    case FileFormat::lm63_1986: return "IES LM-63-1986";
    case FileFormat::lm63_1991: return "IES LM-63-1991";
    case FileFormat::lm63_1995: return "IES LM-63-1995";
    case FileFormat::lm63_2002: return "IES LM-63-2002";
    case FileFormat::lm63_2019: return "IES LM-63-2019";
    case FileFormat::eulumdat: return "EULUMDAT";
  }
  return "unknown";
}

std::string typeName(PhotometricType t) {
  switch (t) {
    case PhotometricType::a: return "A";
    case PhotometricType::b: return "B";
    case PhotometricType::c: return "C";
  }
  return "?";
}

std::string symmetryName(Symmetry s) {
  switch (s) {
    case Symmetry::none: return "none";
    case Symmetry::rotational: return "rotational (one plane for every C)";
    case Symmetry::bilateral_c0_c180: return "about the C0-C180 plane";
    case Symmetry::bilateral_c90_c270: return "about the C90-C270 plane";
    case Symmetry::quadrant: return "about the C0-C180 and C90-C270 planes";
    case Symmetry::lateral: return "lateral (H and -H)";
  }
  return "?";
}

double TiltTable::factorAt(double angle_deg) const {
  if (angles_deg.empty()) return 1.0;
  if (angle_deg <= angles_deg.front()) return factors.front();
  if (angle_deg >= angles_deg.back()) return factors.back();
  const auto hit = locate(angles_deg, angle_deg);
  if (!hit) return 1.0;
  return std::lerp(factors[hit->first], factors[hit->first + 1], hit->second);
}

PhotometricDistribution::PhotometricDistribution(PhotometricData data) : data_(std::move(data)) {
  expand();
  for (const auto& column : values_)
    for (const double v : column) max_cd_ = std::max(max_cd_, v);
  integrate();
  findSupport();
  findBeam();
}

void PhotometricDistribution::expand() {
  u_deg_ = data_.vertical_deg;
  std::vector<std::pair<double, const std::vector<double>*>> columns;
  const bool periodic = data_.type == PhotometricType::c;
  if (data_.symmetry == Symmetry::rotational) {
    columns = {{0.0, &data_.candela.front()}, {360.0, &data_.candela.front()}};
  } else {
    for (size_t h = 0; h < data_.horizontal_deg.size(); ++h)
      for (const double image : mirrorImages(data_.horizontal_deg[h], data_.symmetry))
        columns.emplace_back(periodic ? wrap360(image) : image, &data_.candela[h]);
    // Stable: where a plane and a mirror image coincide (C0 = C360 − 0), the file's own wins.
    std::stable_sort(columns.begin(), columns.end(),
                     [](const auto& l, const auto& r) { return l.first < r.first - kSameAngle; });
    std::vector<std::pair<double, const std::vector<double>*>> unique;
    for (const auto& c : columns)
      if (unique.empty() || c.first - unique.back().first > kSameAngle) unique.push_back(c);
    columns = std::move(unique);
  }
  w_deg_.clear();
  values_.clear();
  for (const auto& [angle, column] : columns) {
    w_deg_.push_back(angle);
    values_.push_back(*column);
  }
  if (!periodic || data_.symmetry == Symmetry::rotational) return;
  // Type C: the grid runs over exactly [0, 360], the 360° column equal to the 0° one.
  if (w_deg_.back() >= 360.0 - kSameAngle) {
    w_deg_.pop_back();
    values_.pop_back();
  }
  if (w_deg_.front() > kSameAngle) {
    const double before = w_deg_.back() - 360.0, after = w_deg_.front();
    const double t = (0.0 - before) / (after - before);
    std::vector<double> at_zero(u_deg_.size());
    for (size_t k = 0; k < at_zero.size(); ++k) at_zero[k] = std::lerp(values_.back()[k], values_.front()[k], t);
    w_deg_.insert(w_deg_.begin(), 0.0);
    values_.insert(values_.begin(), std::move(at_zero));
  }
  w_deg_.push_back(360.0);
  values_.push_back(values_.front());
}

double PhotometricDistribution::gridValue(double u, double w) const {
  const auto iu = locate(u_deg_, u);
  if (!iu) return 0.0;
  // Named copies, not a structured binding: lambdas may not capture those before clang 16.
  const size_t k = iu->first;
  const double tu = iu->second;
  auto along_u = [&](size_t column) {
    return std::lerp(values_[column][k], values_[column][k + 1], tu);
  };
  if (w_deg_.size() == 1) return along_u(0);
  const auto iw = locate(w_deg_, w);
  if (!iw) return 0.0;
  const auto [j, tw] = *iw;
  return std::max(0.0, std::lerp(along_u(j), along_u(j + 1), tw));
}

double PhotometricDistribution::intensityAt(double horizontal_deg, double vertical_deg) const {
  if (data_.type == PhotometricType::c) {
    // γ beyond 180° (or below 0°) is the same direction seen from the opposite plane.
    double c = horizontal_deg, g = vertical_deg;
    if (g < 0.0) {
      g = -g;
      c += 180.0;
    }
    if (g > 180.0) {
      g = 360.0 - g;
      c += 180.0;
    }
    return gridValue(g, wrap360(c));
  }
  return gridValue(vertical_deg, horizontal_deg);
}

Vec3 PhotometricDistribution::direction(double horizontal_deg, double vertical_deg) const {
  const double h = horizontal_deg * kDeg, v = vertical_deg * kDeg;
  switch (data_.type) {
    case PhotometricType::c: return {std::sin(v) * std::cos(h), std::sin(v) * std::sin(h), -std::cos(v)};
    case PhotometricType::a: return {std::cos(v) * std::sin(h), std::sin(v), -std::cos(v) * std::cos(h)};
    case PhotometricType::b: return {std::sin(h), std::cos(h) * std::sin(v), -std::cos(h) * std::cos(v)};
  }
  return {0.0, 0.0, -1.0};
}

double PhotometricDistribution::intensity(const Vec3& d) const {
  const double len = glm::length(d);
  if (!(len > 0.0)) return 0.0;
  const Vec3 u = d / len;
  const double deg = 1.0 / kDeg;
  switch (data_.type) {
    case PhotometricType::c: {
      const double gamma = std::acos(std::clamp(-u.z, -1.0, 1.0)) * deg;
      return gridValue(gamma, wrap360(std::atan2(u.y, u.x) * deg));
    }
    case PhotometricType::a:
      return gridValue(std::asin(std::clamp(u.y, -1.0, 1.0)) * deg, std::atan2(u.x, -u.z) * deg);
    case PhotometricType::b:
      return gridValue(std::atan2(u.y, -u.z) * deg, std::asin(std::clamp(u.x, -1.0, 1.0)) * deg);
  }
  return 0.0;
}

void PhotometricDistribution::integrate() {
  // Type C weighs γ with sin γ; type A its latitude V (the vertical angles), type B its latitude H.
  const Weight fu = data_.type == PhotometricType::c ? Weight::sine
                    : data_.type == PhotometricType::a ? Weight::cosine : Weight::one;
  const Weight fw = data_.type == PhotometricType::b ? Weight::cosine : Weight::one;
  lumens_ = 0.0;
  for (size_t j = 0; j + 1 < w_deg_.size(); ++j) {
    const auto [w0, w1] = hatIntegrals(w_deg_[j], w_deg_[j + 1], fw);
    for (size_t k = 0; k + 1 < u_deg_.size(); ++k) {
      const auto [u0, u1] = hatIntegrals(u_deg_[k], u_deg_[k + 1], fu);
      lumens_ += w0 * (u0 * values_[j][k] + u1 * values_[j][k + 1]) +
                 w1 * (u0 * values_[j + 1][k] + u1 * values_[j + 1][k + 1]);
    }
  }
}

void PhotometricDistribution::findSupport() {
  if (data_.type == PhotometricType::c) {
    // Linear interpolation reaches one grid line beyond the last nonzero row.
    std::optional<size_t> first, last;
    for (size_t k = 0; k < u_deg_.size(); ++k)
      for (const auto& column : values_)
        if (column[k] > 0.0) {
          if (!first) first = k;
          last = k;
        }
    if (!first) {
      min_axis_deg_ = 0.0;
      max_axis_deg_ = 0.0;
      return;
    }
    min_axis_deg_ = u_deg_[*first == 0 ? 0 : *first - 1];
    max_axis_deg_ = u_deg_[std::min(*last + 1, u_deg_.size() - 1)];
    return;
  }
  // Types A/B: the angle from the axis, acos(cos H cos V), is largest at a cell corner.
  max_axis_deg_ = 0.0;
  min_axis_deg_ = 0.0;
  for (size_t j = 0; j < w_deg_.size(); ++j)
    for (size_t k = 0; k < u_deg_.size(); ++k) {
      bool near_light = false;
      for (size_t dj = j == 0 ? 0 : j - 1; dj <= std::min(j + 1, w_deg_.size() - 1); ++dj)
        for (size_t dk = k == 0 ? 0 : k - 1; dk <= std::min(k + 1, u_deg_.size() - 1); ++dk)
          near_light = near_light || values_[dj][dk] > 0.0;
      if (!near_light) continue;
      const Vec3 d = direction(w_deg_[j], u_deg_[k]);
      max_axis_deg_ = std::max(max_axis_deg_, std::acos(std::clamp(-d.z, -1.0, 1.0)) / kDeg);
    }
}

void PhotometricDistribution::findBeam() {
  // Each plane is walked as one signed angle θ; type C: θ ≥ 0 in the plane at C, θ < 0 in the
  // opposite plane C + 180 at γ = −θ.
  const bool c = data_.type == PhotometricType::c;
  const double reach = c ? 180.0 : 90.0;
  auto plane = [&](bool second, double theta) {
    if (c) return intensityAt(second ? 90.0 : 0.0, theta);
    return second ? intensityAt(0.0, theta) : intensityAt(theta, 0.0);
  };
  auto beamOf = [&](bool second) {
    const int n = static_cast<int>(std::round(2.0 * reach / kBeamStep));
    std::vector<double> v(static_cast<size_t>(n) + 1);
    size_t peak = 0;
    for (size_t i = 0; i < v.size(); ++i) {
      v[i] = plane(second, -reach + kBeamStep * static_cast<double>(i));
      if (v[i] > v[peak]) peak = i;
    }
    if (!(v[peak] > 0.0)) return 0.0;
    const double half = 0.5 * v[peak];
    auto crossing = [&](int step) {
      size_t i = peak;
      while (true) {
        const long next = static_cast<long>(i) + step;
        if (next < 0 || next >= static_cast<long>(v.size())) return -reach + kBeamStep * static_cast<double>(i);
        if (v[static_cast<size_t>(next)] < half) {
          const double t = (v[i] - half) / (v[i] - v[static_cast<size_t>(next)]);
          return -reach + kBeamStep * (static_cast<double>(i) + step * t);
        }
        i = static_cast<size_t>(next);
      }
    };
    return crossing(1) - crossing(-1);
  };
  beam_.plane_0_180 = beamOf(false);
  beam_.plane_90_270 = beamOf(true);
}

}  // namespace rad::photometry
