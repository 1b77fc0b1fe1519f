#include "motl/core/track_filter.hpp"

#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace motl {
namespace {

constexpr int kN = 4;
constexpr double kKappa = 3.0 - kN;  // Bayes++ predict_Kappa / observe_Kappa: 3 - n
constexpr double kEpsilon = 1e-9;    // bayestracking's ε in the polar Jacobian

using SigmaPoints = std::array<StateVector, 2 * kN + 1>;

double weight(std::size_t i) { return i == 0 ? kKappa / (kN + kKappa) : 0.5 / (kN + kKappa); }

// x and x ± columns of chol((n+κ)P). Returns false when P is not positive definite.
bool sigma_points(const GaussianState& s, SigmaPoints& out) {
  const StateMatrix scaled = (kN + kKappa) * 0.5 * (s.P + s.P.transpose());
  Eigen::LLT<StateMatrix> llt(scaled);
  if (llt.info() != Eigen::Success) return false;
  const StateMatrix L = llt.matrixL();
  out[0] = s.x;
  for (int i = 0; i < kN; ++i) {
    out[static_cast<std::size_t>(1 + i)] = s.x + L.col(i);
    out[static_cast<std::size_t>(1 + kN + i)] = s.x - L.col(i);
  }
  return true;
}

Eigen::Matrix<double, 2, 4> jacobian(const ObservationModel& m, const StateVector& x) {
  Eigen::Matrix<double, 2, 4> H = Eigen::Matrix<double, 2, 4>::Zero();
  if (m.type == ObservationModelType::kCartesian) {
    H(0, 0) = 1.0;
    H(1, 2) = 1.0;
    return H;
  }
  const double dx = x(0) - m.sensor.x_m;
  const double dy = x(2) - m.sensor.y_m;
  const double d2 = dx * dx + dy * dy;
  const double d = std::sqrt(d2);
  H(0, 0) = -dy / (d2 + kEpsilon);
  H(0, 2) = dx / (d2 + kEpsilon);
  H(1, 0) = dx / (d + kEpsilon);
  H(1, 2) = dy / (d + kEpsilon);
  return H;
}

PredictedObservation linearised(const GaussianState& s, const ObservationModel& m) {
  const Eigen::Matrix<double, 2, 4> H = jacobian(m, s.x);
  PredictedObservation p;
  p.z = observe(m, s.x);
  p.cross = s.P * H.transpose();
  p.S = H * p.cross + m.R;
  return p;
}

void symmetrise(StateMatrix& P) { P = 0.5 * (P + P.transpose()).eval(); }

}  // namespace

const char* to_string(FilterType type) { return type == FilterType::kUkf ? "UKF" : "EKF"; }
const char* to_string(ObservationModelType type) {
  return type == ObservationModelType::kCartesian ? "CARTESIAN" : "POLAR";
}

StateMatrix cv_transition(double dt) {
  StateMatrix F = StateMatrix::Identity();
  F(0, 1) = dt;
  F(2, 3) = dt;
  return F;
}

StateMatrix cv_process_noise(double dt, double sx, double sy) {
  Eigen::Matrix<double, 4, 2> G = Eigen::Matrix<double, 4, 2>::Zero();
  G(0, 0) = 0.5 * dt * dt;
  G(1, 0) = dt;
  G(2, 1) = 0.5 * dt * dt;
  G(3, 1) = dt;
  const Eigen::Vector2d q(sx * sx, sy * sy);
  return G * q.asDiagonal() * G.transpose();
}

void predict(GaussianState& s, double dt, double sx, double sy, FilterType type) {
  if (!(dt > 0.0)) return;
  const StateMatrix F = cv_transition(dt);
  const StateMatrix Q = cv_process_noise(dt, sx, sy);
  SigmaPoints points;
  if (type == FilterType::kUkf && sigma_points(s, points)) {
    // Unscented_scheme::predict with an additive model: sigma points through f, then + Q.
    for (StateVector& p : points) p = F * p;
    StateVector mean = StateVector::Zero();
    for (std::size_t i = 0; i < points.size(); ++i) mean += weight(i) * points[i];
    StateMatrix cov = StateMatrix::Zero();
    for (std::size_t i = 0; i < points.size(); ++i) {
      const StateVector d = points[i] - mean;
      cov += weight(i) * d * d.transpose();
    }
    s.x = mean;
    s.P = cov + Q;
  } else {
    s.x = F * s.x;
    s.P = F * s.P * F.transpose() + Q;
  }
  symmetrise(s.P);
}

Eigen::Vector2d observe_point(const ObservationModel& m, const Eigen::Vector2d& p) {
  if (m.type == ObservationModelType::kCartesian) return p;
  const double dx = p.x() - m.sensor.x_m;
  const double dy = p.y() - m.sensor.y_m;
  return {wrap_angle(std::atan2(dy, dx) - m.sensor.yaw_rad), std::hypot(dx, dy)};
}

Eigen::Vector2d observe(const ObservationModel& m, const StateVector& x) {
  return observe_point(m, Eigen::Vector2d(x(0), x(2)));
}

Eigen::Vector2d innovation(const ObservationModel& m, const Eigen::Vector2d& z, const Eigen::Vector2d& zp) {
  Eigen::Vector2d s = z - zp;
  if (m.type == ObservationModelType::kPolar) s(0) = wrap_angle(s(0));
  return s;
}

Eigen::Matrix2d cartesian_covariance(const ObservationModel& m, const Eigen::Vector2d& p) {
  if (m.type == ObservationModelType::kCartesian) return m.R;
  // p = sensor + range (cos θ, sin θ), θ = bearing + sφ: J = [[-r sinθ, cosθ], [r cosθ, sinθ]].
  const double dx = p.x() - m.sensor.x_m;
  const double dy = p.y() - m.sensor.y_m;
  const double r = std::hypot(dx, dy);
  const double theta = std::atan2(dy, dx);
  Eigen::Matrix2d J;
  J << -r * std::sin(theta), std::cos(theta), r * std::cos(theta), std::sin(theta);
  return J * m.R * J.transpose();
}

PredictedObservation predict_observation(const GaussianState& s, const ObservationModel& m, FilterType type) {
  SigmaPoints points;
  if (type != FilterType::kUkf || m.type == ObservationModelType::kCartesian || !sigma_points(s, points)) {
    // Linear h: the unscented transform is exact and equals the linearisation.
    return linearised(s, m);
  }
  std::array<Eigen::Vector2d, 2 * kN + 1> zs;
  for (std::size_t i = 0; i < points.size(); ++i) zs[i] = observe(m, points[i]);
  // Mean of bearings: average the innovations about the centre point so that the wrap at ±pi
  // cannot split the sigma points.
  Eigen::Vector2d mean_offset = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < zs.size(); ++i) mean_offset += weight(i) * innovation(m, zs[i], zs[0]);
  PredictedObservation p;
  p.z = zs[0] + mean_offset;
  p.z(0) = wrap_angle(p.z(0));
  Eigen::Matrix2d Zp = Eigen::Matrix2d::Zero();
  for (std::size_t i = 0; i < zs.size(); ++i) {
    const Eigen::Vector2d dz = innovation(m, zs[i], p.z);
    Zp += weight(i) * dz * dz.transpose();
    p.cross += weight(i) * (points[i] - s.x) * dz.transpose();
  }
  // UKFilter::predict_observation's "fix for non-positive semidefinite covariance": with
  // W0 = -1/3 the weighted sum alone can be indefinite; adding zXX0 zXX0^T keeps S positive.
  const Eigen::Vector2d d0 = innovation(m, zs[0], p.z);
  p.S = Zp + d0 * d0.transpose() + m.R;
  return p;
}

void update(GaussianState& s, const ObservationModel& m, const PredictedObservation& p, const Eigen::Vector2d& z) {
  const Eigen::Matrix2d S_inv = p.S.inverse();
  const Eigen::Matrix<double, 4, 2> K = p.cross * S_inv;
  s.x += K * innovation(m, z, p.z);
  if (m.type == ObservationModelType::kCartesian) {
    // Joseph form (H is exact here).
    const Eigen::Matrix<double, 2, 4> H = jacobian(m, s.x);
    const StateMatrix I_KH = StateMatrix::Identity() - K * H;
    s.P = I_KH * s.P * I_KH.transpose() + K * m.R * K.transpose();
  } else {
    s.P -= K * p.S * K.transpose();
  }
  symmetrise(s.P);
}

double mahalanobis_squared(const Eigen::Vector2d& s, const Eigen::Matrix2d& S) {
  const double det = S.determinant();
  if (!(det > 0.0) || !(S(0, 0) > 0.0)) return std::numeric_limits<double>::infinity();
  return s.dot(S.inverse() * s);
}

double correlation_log(const Eigen::Vector2d& s, const Eigen::Matrix2d& S) {
  const double d2 = mahalanobis_squared(s, S);
  return std::isfinite(d2) ? d2 + std::log(S.determinant()) : d2;
}

}  // namespace motl
