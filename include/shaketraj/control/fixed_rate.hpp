#pragma once
/// \file fixed_rate.hpp
/// Pieces for lab control code that runs at a fixed rate next to a table controller:
/// a plant emulator stepping any DynamicsModel with classical RK4 at the controller's
/// period, a drive-file player, a displacement servo law, and the loop that ties them
/// together. After construction nothing here allocates (fixed-size Eigen types, one
/// preallocated model workspace; `tests/alloc/alloc_loop.cpp` counts the allocations of
/// the loop), so one tick can run inside a real-time thread.
///
/// See `examples/lab_loop/lab_loop.cpp` for a complete program.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>

#include "shaketraj/control/drive_signal.hpp"
#include "shaketraj/models/model.hpp"

namespace shaketraj {

/// Steps x' = f(x, u, t) with the input held over each step (a zero-order hold, as a
/// DAC holds a controller's output), by the classical 4-stage Runge-Kutta method.
/// The step must resolve the model's fastest mode (for table A's 37 Hz oil column, any
/// controller rate above a few hundred Hz; 1024 Hz gives |lambda h| ~ 0.23).
template <DynamicsModel Model>
class FixedStepPlant {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;

  /// `model` must outlive the plant; `dt` > 0 is the period [s].
  FixedStepPlant(const Model& model, double dt, const State& x0, double t0 = 0.0)
      : model_(&model), dt_(dt), x_(x0), t_(t0) {
    if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("FixedStepPlant: the step must be positive");
  }

  /// Advances one period with `u` held; returns the new state.
  const State& step(const Input& u) {
    const double h = dt_;
    model_->calc(data_, x_, u, t_);
    k1_ = data_.f;
    y_ = x_ + 0.5 * h * k1_;
    model_->calc(data_, y_, u, t_ + 0.5 * h);
    k2_ = data_.f;
    y_ = x_ + 0.5 * h * k2_;
    model_->calc(data_, y_, u, t_ + 0.5 * h);
    k3_ = data_.f;
    y_ = x_ + h * k3_;
    model_->calc(data_, y_, u, t_ + h);
    x_ += (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + data_.f);
    t_ += h;
    return x_;
  }

  /// Restarts from `x0` at `t0`.
  void reset(const State& x0, double t0 = 0.0) {
    x_ = x0;
    t_ = t0;
  }
  /// The current state.
  const State& state() const { return x_; }
  /// The current time [s].
  double time() const { return t_; }
  /// The step (the controller period) [s].
  double dt() const { return dt_; }

 private:
  const Model* model_;
  double dt_;
  State x_;
  double t_;
  typename Model::Data data_;
  State k1_, k2_, k3_, y_;
};

/// Plays a drive signal sample by sample; past its end it holds the last sample
/// (`finished()` tells).
class DrivePlayer {
 public:
  /// `drive` must outlive the player and have at least one sample.
  explicit DrivePlayer(const DriveSignal& drive) : drive_(&drive) {
    if (drive.size() == 0 || drive.x_ref.size() != drive.size())
      throw std::invalid_argument("DrivePlayer: the drive has no samples, or u and x_ref differ in length");
  }
  /// The current sample's spool drive [m] and displacement reference [m]; then advances.
  void next(double& u, double& x_ref) {
    const std::size_t k = std::min(k_, drive_->size() - 1);
    u = drive_->u[k];
    x_ref = drive_->x_ref[k];
    if (k_ < drive_->size()) ++k_;
  }
  /// Every sample has been played.
  bool finished() const { return k_ >= drive_->size(); }
  /// Index of the next sample.
  std::size_t index() const { return k_; }
  /// Back to the first sample.
  void rewind() { k_ = 0; }

 private:
  const DriveSignal* drive_;
  std::size_t k_ = 0;
};

/// The usual outer loop of a servo-hydraulic table: the feed-forward spool drive plus
/// proportional displacement and velocity feedback, clipped to the spool stroke:
///   u = clip(u_ff + kp (x_ref - x) - kv v, -u_max, u_max).
struct DisplacementServo {
  double kp = 0.0;     ///< displacement gain [m of spool per m of table]
  double kv = 0.0;     ///< velocity damping gain [m of spool per m/s of table]
  double u_max = 0.0;  ///< spool stroke [m] (> 0)

  /// The spool command [m] from the feed-forward u_ff, the reference and the measured x, v.
  double command(double u_ff, double x_ref, double x, double v) const {
    return std::clamp(u_ff + kp * (x_ref - x) - kv * v, -u_max, u_max);
  }
};

/// One tick of a fixed-rate loop: read the drive, compute the servo command from the
/// plant's measured position and velocity (states 0 and 1), step the plant. Keeps the
/// largest tracking error seen. Single-input models only.
template <DynamicsModel Model>
class FixedRateLoop {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;
  static_assert(Model::nu == 1, "FixedRateLoop drives one spool");

  /// `model` and `drive` must outlive the loop; the plant runs at the drive's rate from
  /// `x0` at the drive's first sample time.
  FixedRateLoop(const Model& model, const DriveSignal& drive, const DisplacementServo& servo, const State& x0)
      : plant_(model, drive.dt(), x0, drive.t0), player_(drive), servo_(servo) {}

  /// One period; returns false once the drive is finished (the tick still ran, holding
  /// the drive's last sample).
  bool tick() {
    double u_ff = 0.0, x_ref = 0.0;
    player_.next(u_ff, x_ref);
    const State& x = plant_.state();
    last_error_ = x_ref - x(0);
    max_abs_error_ = std::max(max_abs_error_, std::abs(last_error_));
    u_(0) = servo_.command(u_ff, x_ref, x(0), x(1));
    plant_.step(u_);
    ++ticks_;
    return !player_.finished();
  }

  /// The emulated table.
  const FixedStepPlant<Model>& plant() const { return plant_; }
  /// The spool command of the last tick [m].
  double lastCommand() const { return u_(0); }
  double lastError() const { return last_error_; }       ///< x_ref - x before the last step [m]
  double maxAbsError() const { return max_abs_error_; }  ///< over all ticks [m]
  /// Ticks run.
  std::size_t ticks() const { return ticks_; }

 private:
  FixedStepPlant<Model> plant_;
  DrivePlayer player_;
  DisplacementServo servo_;
  Input u_ = Input::Zero();
  double last_error_ = 0.0, max_abs_error_ = 0.0;
  std::size_t ticks_ = 0;
};

}  // namespace shaketraj
