#pragma once
// One target's Bayes filter, after bayestracking (tracking-and-detectors.md §1.1–1.3): state
// x = [x, vx, y, vy] (bayestracking's interleaved order), constant-velocity motion with white
// acceleration noise, and Cartesian or polar observations. Free functions over Eigen types; pure.
//
// EKF and UKF are both provided. The UKF is Julier–Uhlmann's original unscented transform with
// kappa = 3 - n (Bayes++ Unscented_scheme, as bayestracking uses): 2n+1 sigma points
// x ± columns of chol((n+kappa) P), weights W0 = kappa/(n+kappa), Wi = 1/(2(n+kappa)). With the
// linear CV model and the Cartesian model UKF, EKF and KF coincide; they differ for polar.

#include <cstdint>

#include <Eigen/Core>

#include "motl/core/odometry.hpp"

namespace motl {

using StateVector = Eigen::Matrix<double, 4, 1>;
using StateMatrix = Eigen::Matrix<double, 4, 4>;

struct GaussianState {
  StateVector x = StateVector::Zero();  // [x_m, vx_mps, y_m, vy_mps]
  StateMatrix P = StateMatrix::Identity();
};

enum class FilterType : std::uint8_t { kUkf, kEkf };
enum class ObservationModelType : std::uint8_t { kCartesian, kPolar };
const char* to_string(FilterType type);
const char* to_string(ObservationModelType type);

// F of the CV model over dt: x' = x + vx dt, y' = y + vy dt.
StateMatrix cv_transition(double dt_s);
// Q = G diag(q) G^T with G = [[dt²/2, 0], [dt, 0], [0, dt²/2], [0, dt]] and q = [σx², σy²]
// (bayestracking CVModel: "noises are modelled as accelerations", σ in m/s²).
StateMatrix cv_process_noise(double dt_s, double accel_std_x_mps2, double accel_std_y_mps2);

// Predicts by dt_s >= 0 (dt_s == 0 leaves the state as it is).
void predict(GaussianState& state, double dt_s, double accel_std_x_mps2, double accel_std_y_mps2,
             FilterType type);

// An observation model bound to one detection. Cartesian: z = [x, y], R = diag(σx², σy²).
// Polar: z = [bearing_rad, range_m] about `sensor` (h(x) = [atan2(y - sy, x - sx) - sφ,
// hypot(x - sx, y - sy)], bayestracking PolarModel), R = diag(σ_bearing², σ_range²).
struct ObservationModel {
  ObservationModelType type = ObservationModelType::kCartesian;
  Eigen::Matrix2d R = Eigen::Matrix2d::Identity();
  Pose2d sensor;  // polar only: the observer's pose in the tracking frame
};

Eigen::Vector2d observe(const ObservationModel& model, const StateVector& x);
// Observation of a point (e.g. a detection in the tracking frame) under the model.
Eigen::Vector2d observe_point(const ObservationModel& model, const Eigen::Vector2d& p);
// z - zp, with the bearing wrapped to [-pi, pi) for polar (bayestracking normalise()).
Eigen::Vector2d innovation(const ObservationModel& model, const Eigen::Vector2d& z, const Eigen::Vector2d& zp);
// Cartesian covariance of a polar observation at point p (first-order): J R J^T.
Eigen::Matrix2d cartesian_covariance(const ObservationModel& model, const Eigen::Vector2d& p);

struct PredictedObservation {
  Eigen::Vector2d z = Eigen::Vector2d::Zero();   // predicted observation
  Eigen::Matrix2d S = Eigen::Matrix2d::Identity();  // innovation covariance (HPH^T + R)
  Eigen::Matrix<double, 4, 2> cross = Eigen::Matrix<double, 4, 2>::Zero();  // P H^T (or Pxz)
};

PredictedObservation predict_observation(const GaussianState& state, const ObservationModel& model,
                                         FilterType type);
// Kalman update with an observation z whose prediction is `predicted` (from the same state).
// EKF uses the Joseph form; the UKF subtracts K S K^T. Both keep P symmetric.
void update(GaussianState& state, const ObservationModel& model, const PredictedObservation& predicted,
            const Eigen::Vector2d& z);

// sᵀS⁻¹s (squared Mahalanobis distance) and the NN cost sᵀS⁻¹s + ln|S| (Bogler 1989,
// bayestracking correlation_log). Return +inf for a non-positive-definite S.
double mahalanobis_squared(const Eigen::Vector2d& s, const Eigen::Matrix2d& S);
double correlation_log(const Eigen::Vector2d& s, const Eigen::Matrix2d& S);

// sqrt(χ²₂(0.99)): the association and track-birth gate on the Mahalanobis distance (AM::gate(2)).
inline constexpr double kGate2Dof = 3.035;

}  // namespace motl
