#include "shaketraj/io/identify_output.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "shaketraj/io/plot.hpp"
#include "shaketraj/io/table_config.hpp"

namespace shaketraj {

namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// The comment block both identified files start with: the command, the fit, the estimates.
std::string identifiedHeader(const IdentifyConfig& config, const IdentificationResult& result) {
  const IdentificationSummary& s = result.summary;
  std::ostringstream o;
  o << "# Identified by `shaketraj " << config.command << " " << config.source << "` from " << config.measured.path
    << "\n"
    << "# " << s.briefReport() << "\n"
    << "# estimate (std error, relative):\n";
  for (const FitEstimate& e : s.estimates) {
    o << "#   " << e.name << " = " << fmt("%.8g", e.value) << " " << e.unit << " (+- " << fmt("%.3g", e.std_error)
      << ", " << fmt("%.3g", 100.0 * e.relative_std_error) << " %)";
    if (!e.identifiable) o << "  NOT IDENTIFIABLE from this trial: " << e.note;
    o << "\n";
  }
  return o.str();
}

}  // namespace

std::string identifiedTableYaml(const IdentifyConfig& config, const IdentificationResult& result) {
  std::ostringstream o;
  o << identifiedHeader(config, result);
  TableConfig t = config.table;
  t.params = result.table;
  t.name = (config.table.name.empty() ? std::string("table") : config.table.name) + ", identified";
  t.params.specimen = {};  // in identified_specimen.yaml
  o << tableConfigToYaml(t);
  return o.str();
}

std::string identifiedSpecimenYaml(const IdentifyConfig& config, const IdentificationResult& result) {
  if (result.table.specimen.empty()) return {};
  SpecimenConfig sc;
  sc.params = result.table.specimen;
  sc.name =
      (config.table.specimen_name.empty() ? std::string("specimen") : config.table.specimen_name) + ", identified";
  return identifiedHeader(config, result) + specimenConfigToYaml(sc);
}

Json identifySummaryJson(const IdentifyConfig& config, const MeasuredTrial& trial, const IdentificationResult& result) {
  const IdentificationSummary& s = result.summary;
  Json params = Json::object();
  for (const FitEstimate& e : s.estimates) {
    Json p = Json::object();
    p.set("initial", Json(e.initial))
        .set("value", Json(e.value))
        .set("std_error", Json(e.std_error))
        .set("relative_std_error", Json(e.relative_std_error))
        .set("lower", Json(e.lower))
        .set("upper", Json(e.upper))
        .set("unit", e.unit)
        .set("at_bound", e.at_bound)
        .set("identifiable", e.identifiable)
        .set("note", e.note);
    params.set(e.name, std::move(p));
  }
  Json names = Json::array();
  for (const FitEstimate& e : s.estimates) names.push(e.name);
  Json matrix = Json::array();
  for (Eigen::Index i = 0; i < s.correlation.rows(); ++i) {
    std::vector<double> row(static_cast<std::size_t>(s.correlation.cols()));
    for (Eigen::Index j = 0; j < s.correlation.cols(); ++j) row[static_cast<std::size_t>(j)] = s.correlation(i, j);
    matrix.push(Json::numbers(row));
  }
  Json corr = Json::object();
  corr.set("names", std::move(names)).set("matrix", std::move(matrix));
  Json rms = Json::object(), rms_m = Json::object(), rms_0 = Json::object(), weights = Json::object(),
       autocorrelation = Json::object();
  for (const ChannelFit& c : s.channels) {
    if (!trial.has(c.channel)) continue;
    rms.set(toString(c.channel), Json(c.rms_residual));
    rms_m.set(toString(c.channel), Json(c.rms_measured));
    rms_0.set(toString(c.channel), Json(c.rms_initial));
    weights.set(toString(c.channel), Json(c.fitted ? c.weight : 0.0));
    autocorrelation.set(toString(c.channel), Json(c.residual_autocorrelation));
  }
  std::vector<double> sv(static_cast<std::size_t>(s.singular_values.size()));
  for (Eigen::Index k = 0; k < s.singular_values.size(); ++k) sv[static_cast<std::size_t>(k)] = s.singular_values(k);
  Json j = Json::object();
  j.set("status", toString(s.status))
      .set("converged", s.converged())
      .set("message", s.message)
      .set("parameters", std::move(params))
      .set("correlation", std::move(corr))
      .set("singular_values", Json::numbers(sv))
      .set("rms_residual", std::move(rms))
      .set("rms_measured", std::move(rms_m))
      .set("rms_initial", std::move(rms_0))
      .set("weights", std::move(weights))
      .set("residual_autocorrelation", std::move(autocorrelation))
      .set("residuals_white", s.residualsWhite())
      .set("iterations", s.iterations)
      .set("simulations", s.simulations)
      .set("cost", Json(s.cost))
      .set("initial_cost", Json(s.initial_cost))
      .set("gradient_norm", Json(s.gradient_norm))
      .set("time_s", s.time_s)
      .set("samples", static_cast<unsigned long>(s.samples))
      .set("dt_s", trial.dt)
      .set("substeps", s.substeps)
      .set("measured", config.measured.path)
      .set("table", config.table.name);
  return j;
}

std::string identifyFitCsv(const MeasuredTrial& trial, const IdentificationResult& result) {
  std::string out = "t";
  std::vector<int> chans;
  for (int c = 0; c < kTrialChannelCount; ++c)
    if (trial.has(static_cast<TrialChannel>(c))) {
      chans.push_back(c);
      const std::string n = toString(static_cast<TrialChannel>(c));
      out += "," + n + "_measured," + n + "_model";
    }
  out += "\n";
  char b[64];
  for (std::size_t k = 0; k < trial.size(); ++k) {
    int n = std::snprintf(b, sizeof b, "%.12g", trial.t0 + static_cast<double>(k) * trial.dt);
    out.append(b, static_cast<std::size_t>(n));
    for (const int c : chans) {
      const auto kk = static_cast<Eigen::Index>(k);
      const double model = result.fit.y.cols() > kk ? result.fit.y(c, kk) : std::nan("");
      n = std::snprintf(b, sizeof b, ",%.10g,%.10g", trial.channel(static_cast<TrialChannel>(c))[k], model);
      out.append(b, static_cast<std::size_t>(n));
    }
    out.push_back('\n');
  }
  return out;
}

bool plotIdentificationFit(const std::string& png_path, const MeasuredTrial& trial,
                           const IdentificationResult& result) {
  std::vector<PlotPanel> panels;
  std::vector<double> t(trial.size());
  for (std::size_t k = 0; k < t.size(); ++k) t[k] = trial.t0 + static_cast<double>(k) * trial.dt;
  PlotPanel residuals;
  residuals.ylabel = "residual [% of RMS]";
  for (int c = 0; c < kTrialChannelCount; ++c) {
    const auto ch = static_cast<TrialChannel>(c);
    if (!trial.has(ch)) continue;
    const std::vector<double>& m = trial.channel(ch);
    std::vector<double> model(m.size()), res(m.size());
    const ChannelFit& cf = result.summary.channels[static_cast<std::size_t>(c)];
    for (std::size_t k = 0; k < m.size(); ++k) {
      const auto kk = static_cast<Eigen::Index>(k);
      model[k] = result.fit.y.cols() > kk ? result.fit.y(c, kk) : std::nan("");
      res[k] = 100.0 * (model[k] - m[k]) / cf.rms_measured;
    }
    PlotPanel p;
    p.ylabel = std::string(toString(ch)) + " [" + unitOf(ch) + "]";
    p.series.push_back({"measured", t, m, false});
    p.series.push_back({"model", t, model, true});
    panels.push_back(std::move(p));
    residuals.series.push_back({std::string(toString(ch)) + (cf.fitted ? "" : " (not fitted)"), t, res, false});
  }
  panels.push_back(std::move(residuals));
  PlotOptions o;
  o.title = "identify: measured vs model (" + std::string(toString(result.summary.status)) + ")";
  o.xlabel = "t [s]";
  o.height = 250 * static_cast<int>(panels.size());
  return plotPanelsPng(png_path, panels, o);
}

}  // namespace shaketraj
