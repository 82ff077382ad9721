#include "shaketraj/io/iterate_output.hpp"

#include "shaketraj/io/identify_output.hpp"

namespace shaketraj {

namespace {

Json errorJson(const TrackingError& e) {
  return Json::object()
      .set("rms_accel_error", e.rms_accel)
      .set("max_accel_error", e.max_accel)
      .set("rms_position_error", e.rms_position)
      .set("max_position_error", e.max_position);
}

}  // namespace

Json iterateSummaryJson(const DriveIterationResult& r, const IterateConfig& c, const MeasuredTrial& trial) {
  const bool model = r.method == DriveIterationOptions::Method::Model;
  Json j = Json::object();
  const bool fit_failed = r.identification && !r.identification->summary.converged();
  const std::string status = r.converged() ? "converged"
                             : fit_failed  ? "identification_" + std::string(toString(r.identification->summary.status))
                                           : toString(r.solver.status);
  j.set("status", status)
      .set("converged", r.converged())
      .set("method", toString(r.method))
      .set("gain", c.iteration.gain)
      .set("time_s", r.time_s)
      .set("units", "SI: m, m/s^2, s")
      .set("measured", errorJson(r.measured))
      .set("model_played", errorJson(r.model_played))
      .set("predicted", errorJson(r.predicted))
      .set("window", Json::numbers({r.t0, r.t0 + r.dt * static_cast<double>(r.drive.size() - 1)}))
      .set("dt", r.dt)
      .set("samples", r.drive.size())
      .set("drive", c.drive_path)
      .set("measured_path", c.measured.path)
      .set("record", Json::object().set("path", c.record.path).set("scale", c.record.scale))
      .set("table", c.table.name)
      .set("disturbance", Json::object()
                              .set("cutoff_hz", model ? c.iteration.disturbance_cutoff_hz : 0.0)
                              .set("position_noise", r.smoother.position_noise)
                              .set("acceleration_noise", r.smoother.acceleration_noise)
                              .set("crossover_hz", r.smoother.crossover_hz));
  if (r.identification) {
    j.set("identification", identifySummaryJson(c.identifyJob(), trial, *r.identification));
  }
  if (model) {
    Json solver = Json::object();
    solver.set("solver", r.solver.solver)
        .set("status", toString(r.solver.status))
        .set("message", r.solver.message)
        .set("objective", r.solver.objective)
        .set("evaluations", r.solver.evaluations)
        .set("time_s", r.solver.time_s);
    if (r.solver.pronto) solver.set("iterations", r.solver.pronto->iterations);
    j.set("solver", std::move(solver));
  } else {
    j.set("frf", Json::object()
                     .set("segments", r.frf.segments)
                     .set("bins_corrected", r.frf_bins_corrected)
                     .set("bins_in_band", r.frf_bins_in_band)
                     .set("clipped", r.clipped)
                     .set("frf_predicted_rms_accel_error", r.frf_predicted_rms_accel)
                     .set("regularization", c.iteration.frf_update.regularization)
                     .set("coherence_threshold", c.iteration.frf_update.coherence_threshold)
                     .set("f_min", c.iteration.frf_update.f_min)
                     .set("f_max", c.iteration.frf_update.f_max));
  }
  return j;
}

DriveSignal nextDrive(const DriveIterationResult& r, const DriveSignal& played) {
  DriveSignal d;
  d.rate_hz = played.rate_hz;
  d.t0 = played.t0;
  d.scaling = played.scaling;
  d.u = r.drive;
  d.command.resize(d.u.size());
  for (std::size_t k = 0; k < d.u.size(); ++k) d.command[k] = d.scaling.command(d.u[k]);
  const auto& s = r.next.solution;
  d.x_ref.resize(d.u.size());
  d.v_ref.resize(d.u.size());
  d.a_ref.resize(d.u.size());
  for (std::size_t k = 0; k < d.u.size(); ++k) {
    d.x_ref[k] = s.x_desired[k](0);
    d.v_ref[k] = s.x_desired[k](1);
    d.a_ref[k] = r.next.accel_desired[k];
  }
  return d;
}

}  // namespace shaketraj
