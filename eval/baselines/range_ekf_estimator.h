// Baseline 2: range-based relative EKF after Li, Coppola, De Wagter and de
// Croon, "An autonomous swarm of micro flying robots with range-based relative
// localization" (2021, arXiv 2003.05853). See docs/baselines.md.
//
// Drone i runs one 3-state EKF per other drone j it ranges with:
//   x = [x_ij, y_ij, ψ_ij]   position of j in i's yaw-aligned body frame and
//                            relative yaw ψ_j − ψ_i.
// Inputs u = [v_xi, v_yi, r_i, v_xj, v_yj, r_j]: both drones' horizontal
// velocities in their own yaw-aligned body frames and their yaw rates, all
// from VIO (velocity rotated by the VIO yaw, yaw rate by differencing VIO yaw).
// Process model (i's frame rotates at r_i):
//   ẋ = cos ψ·v_xj − sin ψ·v_yj − v_xi + r_i·y
//   ẏ = sin ψ·v_xj + cos ψ·v_yj − v_yi − r_i·x
//   ψ̇ = r_j − r_i
// Measurement: the UWB range with the exchanged height difference folded in,
//   h(x) = sqrt(x² + y² + Δz²),  Δz = z_j − z_i.
#ifndef SWARMFUSE_EVAL_BASELINES_RANGE_EKF_ESTIMATOR_H_
#define SWARMFUSE_EVAL_BASELINES_RANGE_EKF_ESTIMATOR_H_

#include <Eigen/Core>
#include <deque>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "core/pose4.h"
#include "core/relative_estimator.h"

namespace swarmfuse::baselines {

using RelativeState = Eigen::Vector3d;               // [x_ij, y_ij, ψ_ij]
using RelativeInputs = Eigen::Matrix<double, 6, 1>;  // [v_xi, v_yi, r_i, v_xj, v_yj, r_j]
using InputJacobian = Eigen::Matrix<double, 3, 6>;

// Tuning; docs/baselines.md explains each choice. The model and update are
// the paper's; the defaults are tuned for VIO inputs and σ ≈ 0.1 m UWB, both
// much better than the paper's optical-flow velocities and ranges.
struct EkfOptions {
  // Input noise, as white-noise power spectral densities of each horizontal
  // velocity component and each yaw rate of both drones; a step of dt adds
  // B·diag(Σ)·Bᵀ·dt. The firmware adds B·diag(Qv, Qr)·Bᵀ·dt² per 100 Hz
  // step with Qv = 1 (m/s)², Qr = 0.7 (rad/s)², i.e. densities of 0.01 m²/s
  // and 0.007 rad²/s, which on our synthetic tests leave ~1 m / ~10° errors.
  double velocity_psd = 0.0025;  // m²/s: 0.05 m/s/√Hz
  double yaw_rate_psd = 1e-4;    // rad²/s: 0.01 rad/s/√Hz
  // σ of a range whose message carries no std (NaN or ≤ 0).
  double default_range_std_m = 0.1;
  // How a filter starts (and restarts), from the first range r it gets.
  enum class Init {
    // The firmware's: state (initial_x_m, initial_y_m, initial_yaw_rad) with
    // σ initial_position_std_m (√1000 m there) and initial_yaw_std_rad. With
    // the height folded in, the range has no gradient at x = y = 0 and the
    // first updates off it overshoot by tens of metres; and since S = σ²
    // there, it needs innovation_gate_chi2 = 0 (docs/baselines.md).
    kFixed,
    // On the measured circle: horizontal range ρ = sqrt(r² − Δz²) along
    // initial_bearing_rad, σ_range radially and ρ tangentially (the bearing
    // is unknown), yaw initial_yaw_rad with σ initial_yaw_std_rad.
    kRangeCircle,
  };
  Init init = Init::kRangeCircle;
  double initial_x_m = 0.0;                    // kFixed
  double initial_y_m = 0.0;                    // kFixed
  double initial_position_std_m = 31.6227766;  // kFixed; √1000 as in the firmware
  double initial_bearing_rad = 0.0;            // kRangeCircle; 0 = straight ahead
  double initial_yaw_rad = 0.0;
  // π/√3, the σ of a yaw uniform on the circle (the firmware uses 1 rad).
  double initial_yaw_std_rad = 1.8138;
  // Longest Euler step of the process model (the firmware runs at 100 Hz).
  double max_step_s = 0.01;
  // Ranges with ν²/S above this are rejected (16 = 4σ). ≤ 0 disables gating.
  double innovation_gate_chi2 = 16.0;
  // After this many consecutive rejections the filter is assumed lost and
  // restarted from the initial state (reported as a re-initialization).
  // ≤ 0 never restarts.
  int max_consecutive_rejections = 50;
  // ... or after at least min_rejections_to_restart consecutive rejections
  // spanning lost_after_s: the same 2.5 s as 50 refusals at 20 Hz, but also
  // for sparse ranges (~1 Hz or less), where 50 refusals would take minutes.
  // lost_after_s ≤ 0 disables this rule.
  double lost_after_s = 2.5;
  int min_rejections_to_restart = 3;
  // A drone's motion is never extrapolated more than this past its newest
  // VIO sample: propagation stops there until new inputs arrive.
  double max_input_hold_s = 0.2;
  // Advance keeps every filter propagated to now − this, so a range stamped
  // up to this long before it is processed still updates the state of its
  // own time, and Predict never integrates more than this (plus the gap to
  // the last range) forward. Later ranges update the filter's current state.
  double max_range_latency_s = 0.5;
  // VIO inputs older than this (behind a drone's newest sample) are dropped;
  // keep it well above max_range_latency_s.
  double input_history_s = 5.0;
  // Minimum spacing of the kSolve outputs of one target (10 Hz).
  double solve_period_s = 0.1;
};

// Continuous-time process model f(x, u) with ∂f/∂x (A) and ∂f/∂u (B).
RelativeState RelativeMotion(const RelativeState& x, const RelativeInputs& u,
                             Eigen::Matrix3d* A = nullptr, InputJacobian* B = nullptr);

// One Euler step x + f(x, u)·dt, with its Jacobians F = I + A·dt, G = B·dt.
// The yaw is wrapped.
RelativeState PropagateRelativeState(const RelativeState& x, const RelativeInputs& u, double dt,
                                     Eigen::Matrix3d* F = nullptr, InputJacobian* G = nullptr);

// Discrete process noise of one step of length dt: B·Σ·Bᵀ·dt, Σ the diagonal
// of input densities. B is taken at x.
Eigen::Matrix3d ProcessNoise(const RelativeState& x, const RelativeInputs& u, double dt,
                             const EkfOptions& options);

// h(x) = sqrt(x² + y² + Δz²) and H = ∂h/∂x (1×3; zero on yaw). The norm is
// kept ≥ 1e-4 m (the firmware adds 1e-4 m), which keeps H finite.
double PredictRange(const RelativeState& x, double dz, Eigen::RowVector3d* H = nullptr);

class RangeEkfEstimator : public RelativeEstimatorInterface {
 public:
  // `height_offsets` o_d turn VIO z into a height shared by all drones
  // (z_d + o_d); see HeightOffsetsFromGroundTruth. Drones without an entry
  // get 0, i.e. their VIO z origins are assumed to be one common ground.
  explicit RangeEkfEstimator(DroneId self, const EkfOptions& options = {},
                             std::map<DroneId, double> height_offsets = {});

  DroneId self() const override { return self_; }
  void OnMessage(const BroadcastMessage& msg) override;
  void Advance(Time now, std::vector<RelativeEstimate>* solves) override;
  void Predict(Time now, std::vector<RelativeEstimate>* out) const override;
  std::vector<InitEvent> TakeInitEvents() override;
  std::vector<SolveStats> TakeSolveStats() override;
  std::string name() const override { return "range_ekf"; }

  const EkfOptions& options() const { return options_; }

  // Filter state of one target, for tests and diagnostics.
  struct FilterView {
    Time t = 0.0;
    RelativeState x = RelativeState::Zero();
    Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
    int accepted = 0;  // range updates applied
    int rejected = 0;  // ranges refused by the gate
  };
  // Targets with a filter, and one filter's state (false if none).
  std::vector<DroneId> Targets() const;
  bool GetFilter(DroneId target, FilterView* view) const;
  // Ranges dropped because a drone's VIO had not been heard yet.
  int ranges_without_inputs() const { return ranges_without_inputs_; }

 private:
  // One VIO sample as inputs: body-frame horizontal velocity, height and the
  // yaw rate from this sample to the next (the last one copies the previous).
  struct InputSample {
    Time t = 0.0;
    double vx = 0.0, vy = 0.0;  // yaw-aligned body frame, m/s
    double z = 0.0, vz = 0.0;   // VIO height and its rate
    double yaw = 0.0;
    double yaw_rate = 0.0;
  };
  // Inputs of one drone valid from `t` until `next_t`.
  struct InputSegment {
    double vx = 0.0, vy = 0.0, r = 0.0;
    Time next_t = std::numeric_limits<double>::infinity();
  };
  struct Filter {
    Time t = 0.0;
    RelativeState x = RelativeState::Zero();
    Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
    int accepted = 0;
    int rejected = 0;
    int consecutive_rejections = 0;
    Time first_rejection_t = 0.0;  // of the current run of rejections
    bool has_update = false;       // a range was applied since the last solve output
    Time last_solve_t = -std::numeric_limits<double>::infinity();
  };

  void AddVio(const VioSample& s);
  void ProcessRange(const UwbRange& r, int* accepted);
  // Starts `f` at time t from a range r (m, σ in m) and height difference dz.
  void Reset(Filter* f, Time t, double r, double sigma, double dz) const;
  InputSegment InputAt(DroneId drone, Time t) const;
  // Height of `drone` in the shared frame at t (VIO z + offset), hold-bounded.
  double HeightAt(DroneId drone, Time t) const;
  // Latest time the process model may reach for target j (inputs hold-bounded).
  Time PropagationLimit(DroneId target) const;
  void Propagate(DroneId target, Time t_end, Filter* f) const;
  RelativeEstimate Output(DroneId target, const RelativeState& x, Time t,
                          RelativeEstimate::Kind kind) const;

  DroneId self_;
  EkfOptions options_;
  std::map<DroneId, double> height_offsets_;
  std::map<DroneId, std::deque<InputSample>> inputs_;
  std::map<DroneId, Filter> filters_;
  std::vector<UwbRange> pending_ranges_;
  std::vector<InitEvent> init_events_;
  std::vector<SolveStats> solve_stats_;
  int ranges_without_inputs_ = 0;
};

}  // namespace swarmfuse::baselines

#endif  // SWARMFUSE_EVAL_BASELINES_RANGE_EKF_ESTIMATOR_H_
