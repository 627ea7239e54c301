#include "run_evaluation.hpp"

#include <algorithm>
#include <iterator>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include <unsupported/Eigen/FFT>

#include "rths/version.hpp"

namespace rths::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// RMS(a - b) / RMS(b) and max|a - b| / max|b| over the samples where b is a number.
struct ErrorRatios {
  double rms = kNaN, peak = kNaN;
};

ErrorRatios error_ratios(const std::vector<double>& a, const std::vector<double>& b) {
  double e2 = 0.0, b2 = 0.0, emax = 0.0, bmax = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (std::isnan(b[k])) continue;
    if (std::isnan(a[k])) return {};  // a floor the record does not have (not on the bus): unknown
    const double e = a[k] - b[k];
    e2 += e * e;
    b2 += b[k] * b[k];
    emax = std::max(emax, std::abs(e));
    bmax = std::max(bmax, std::abs(b[k]));
  }
  ErrorRatios r;
  if (b2 > 0.0) r.rms = std::sqrt(e2 / b2);  // the sample counts cancel
  if (bmax > 0.0) r.peak = emax / bmax;
  return r;
}

// Pearson's correlation of x[0 .. n-k) and y[k .. n).
double lagged_correlation(const std::vector<double>& x, const std::vector<double>& y, std::size_t k) {
  const std::size_t m = x.size() - k;
  double sx = 0.0, sy = 0.0;
  for (std::size_t i = 0; i < m; ++i) sx += x[i], sy += y[i + k];
  const double mx = sx / static_cast<double>(m), my = sy / static_cast<double>(m);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    const double dx = x[i] - mx, dy = y[i + k] - my;
    sxy += dx * dy, sxx += dx * dx, syy += dy * dy;
  }
  return sxx > 0.0 && syy > 0.0 ? sxy / std::sqrt(sxx * syy) : kNaN;
}

// The largest peak above DC, refined by a parabola through it and its neighbours.
double peak_frequency(const Spectrum& s) {
  if (s.amplitude.size() < 3) return 0.0;
  std::size_t best = 1;
  for (std::size_t m = 2; m < s.amplitude.size(); ++m)
    if (s.amplitude[m] > s.amplitude[best]) best = m;
  const double dw = s.omega_rad_s[1];
  if (best + 1 >= s.amplitude.size()) return s.omega_rad_s[best];
  const double a = s.amplitude[best - 1], b = s.amplitude[best], c = s.amplitude[best + 1];
  const double den = a - 2.0 * b + c;
  const double shift = den != 0.0 ? 0.5 * (a - c) / den : 0.0;
  return (static_cast<double>(best) + std::clamp(shift, -0.5, 0.5)) * dw;
}

std::vector<double> interface_history(const RunRecord& run, std::size_t j, const std::vector<std::vector<double>>& floors) {
  const model::InterfaceFloors& f = run.interfaces[j];
  std::vector<double> x = floors[f.plus - 1];
  if (f.minus > 0)
    for (std::size_t k = 0; k < x.size(); ++k) x[k] -= floors[f.minus - 1][k];
  return x;
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json number_or_null(const std::optional<double>& v) { return v ? number_or_null(*v) : nlohmann::json(nullptr); }

}  // namespace

EvaluationOptions evaluation_options(const limit::LimitArtifact* limit) {
  EvaluationOptions o;
  if (limit == nullptr) return o;
  double largest = limit->tau_cr_s;
  for (int i = 0; i < limit->interval_count; ++i) largest = std::max(largest, limit->stable_intervals[static_cast<std::size_t>(i)].hi_s);
  o.max_lag_s = 2.0 * largest;
  o.omega_cr_rad_s = limit->omega_cr_rad_s;
  return o;
}

Spectrum amplitude_spectrum(const double* s, std::size_t n, double dt) {
  Spectrum out;
  if (n < 4) return out;
  std::size_t N = 1;
  while (N < n) N <<= 1;
  double mean = 0.0;
  for (std::size_t k = 0; k < n; ++k) mean += s[k];
  mean /= static_cast<double>(n);
  std::vector<double> w(N, 0.0);
  double gain = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double hann = 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(n - 1)));
    w[k] = hann * (s[k] - mean);
    gain += hann;
  }
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> X;
  fft.fwd(X, w);
  const double dw = 2.0 * std::numbers::pi / (static_cast<double>(N) * dt);
  for (std::size_t m = 0; m <= N / 2; ++m) {
    out.omega_rad_s.push_back(static_cast<double>(m) * dw);
    out.amplitude.push_back((m == 0 ? 1.0 : 2.0) * std::abs(X[m]) / gain);
  }
  return out;
}

nlohmann::json evaluation_summary(const RunRecord& run, const limit::LimitArtifact* limit) {
  Evaluation e;
  if (const std::string why = evaluate(run, evaluation_options(limit), e); !why.empty()) return {{"error", why}};
  return evaluation_json(run, e);
}

void set_reference(RunRecord& run, const std::vector<Eigen::VectorXd>& floors) {
  const std::size_t n = run.time_s.size();
  run.reference_m.assign(run.floors_m.size(), std::vector<double>(n, kNaN));
  for (std::size_t k = 0; k < n && k < floors.size(); ++k)
    for (std::size_t f = 0; f < run.reference_m.size(); ++f) run.reference_m[f][k] = floors[k](static_cast<Eigen::Index>(f));
}

std::vector<model::InterfaceFloors> imposed_floors(const std::vector<model::Story>& stories) {
  std::vector<model::InterfaceFloors> r;
  for (std::size_t i = 0; i < stories.size(); ++i)
    if (model::interface_story(stories.data(), stories.size(), i)) r.push_back(model::interface_floors(stories.data(), stories.size(), i));
  return r;
}

std::string evaluate(const RunRecord& run, const EvaluationOptions& opt, Evaluation& out) {
  const std::size_t n = run.time_s.size();
  if (n < 4) return "a run needs at least 4 samples (got " + std::to_string(n) + ")";
  if (run.floors_m.empty()) return "no floor displacements";
  if (run.interfaces.empty()) return "the model has no interface story";
  const double dt = run.time_s[1] - run.time_s[0];
  if (!(dt > 0.0)) return "the time step is not positive";
  // A fixed step, to the precision of the file's times: history.csv prints 9 significant digits,
  // so at 600 s a step is only good to a few microseconds.
  for (std::size_t k = 1; k + 1 < n; ++k)
    if (std::abs(run.time_s[k + 1] - run.time_s[k] - dt) > 1e-3 * dt + 1e-8 * std::abs(run.time_s[k + 1]))
      return "the samples are not at a fixed step: " + std::to_string(run.time_s[k]) + " s to " + std::to_string(run.time_s[k + 1]) +
             " s, the first step " + std::to_string(dt) + " s";
  if (run.reference_m.size() != run.floors_m.size()) return "the reference has another number of floors than the run";
  for (std::size_t f = 0; f < run.floors_m.size(); ++f)
    if (run.floors_m[f].size() != n || run.reference_m[f].size() != n) return "floor " + std::to_string(f + 1) + ": not one value per sample";
  if (!run.actuators.empty() && run.actuators.size() != run.interfaces.size())
    return "the run has " + std::to_string(run.actuators.size()) + " actuators, the model " + std::to_string(run.interfaces.size()) + " interface stories";
  for (const model::InterfaceFloors& i : run.interfaces)
    if (i.plus < 1 || i.plus > run.floors_m.size() || i.minus >= i.plus) return "an interface names a floor the run does not have";

  out = Evaluation{};
  out.omega_cr_rad_s = opt.omega_cr_rad_s;
  const std::size_t max_lag = std::min<std::size_t>(n - 2, opt.max_lag_s > 0.0 ? static_cast<std::size_t>(std::ceil(opt.max_lag_s / dt)) : 49);
  for (std::size_t j = 0; j < run.actuators.size(); ++j) {
    const RunRecord::Actuator& a = run.actuators[j];
    if (a.target_m.size() != n || a.command_m.size() != n || a.measured_m.size() != n)
      return "actuator " + std::to_string(j + 1) + ": not one target, command and measured value per sample";
    ActuatorEvaluation e;
    double best = -2.0;
    for (std::size_t k = 0; k <= max_lag; ++k) {
      const double r = lagged_correlation(a.command_m, a.measured_m, k);
      if (r > best) best = r, e.J1_s = static_cast<double>(k) * dt;
    }
    if (best < -1.5) e.J1_s = kNaN;  // a constant command or measurement: no correlation
    const ErrorRatios tracking = error_ratios(a.measured_m, a.target_m);
    e.J2 = tracking.rms;
    e.J3 = tracking.peak;
    const std::vector<double> ref = interface_history(run, j, run.reference_m);
    const ErrorRatios vs_reference = error_ratios(a.measured_m, ref);
    e.J4 = vs_reference.rms;
    e.J5 = vs_reference.peak;
    double peak = 0.0, ref_peak = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      peak = std::max(peak, std::abs(a.measured_m[k]));
      if (!std::isnan(ref[k])) ref_peak = std::max(ref_peak, std::abs(ref[k]));
    }
    e.peak_displacement_error_ratio = ref_peak > 0.0 ? (peak - ref_peak) / ref_peak : kNaN;
    e.tracking_indicator_m2.assign(n, 0.0);
    double A = 0.0, TA = 0.0;
    for (std::size_t k = 0; k + 1 < n; ++k) {
      A += 0.5 * (a.measured_m[k + 1] + a.measured_m[k]) * (a.command_m[k + 1] - a.command_m[k]);
      TA += 0.5 * (a.command_m[k + 1] + a.command_m[k]) * (a.measured_m[k + 1] - a.measured_m[k]);
      e.tracking_indicator_m2[k + 1] = 0.5 * (TA - A);
    }
    out.actuators.push_back(std::move(e));
  }

  for (std::size_t f = 0; f < run.floors_m.size(); ++f) {
    FloorEvaluation fe;
    const ErrorRatios r = error_ratios(run.floors_m[f], run.reference_m[f]);
    fe.rms_error_ratio = r.rms;
    fe.peak_error_ratio = r.peak;
    for (const model::InterfaceFloors& i : run.interfaces) fe.imposed = fe.imposed || (i.minus == 0 && i.plus == f + 1);
    out.floors.push_back(fe);
  }
  int taken = 0;
  for (std::size_t f = 0; f < out.floors.size() && taken < 2; ++f) {
    if (out.floors[f].imposed) continue;
    if (taken++ == 0) {
      out.J6 = out.floors[f].rms_error_ratio, out.J8 = out.floors[f].peak_error_ratio;
      out.J6_J8_floor = static_cast<int>(f + 1);
    } else {
      out.J7 = out.floors[f].rms_error_ratio, out.J9 = out.floors[f].peak_error_ratio;
      out.J7_J9_floor = static_cast<int>(f + 1);
    }
  }

  // The spectrum of the test: up to the first event (after a trip the actuator ramps home, after
  // a divergence the numbers are the integrator's, not the structure's).
  const std::vector<double> x = run.actuators.empty() ? interface_history(run, 0, run.floors_m) : run.actuators[0].measured_m;
  const std::optional<double> event = first_event_s(run);
  const auto index_after = [&](double t) {
    return static_cast<std::size_t>(std::upper_bound(run.time_s.begin(), run.time_s.end(), t) - run.time_s.begin());
  };
  const std::size_t span = event ? std::max<std::size_t>(index_after(*event), std::min<std::size_t>(n, 16)) : n;
  out.interface_spectrum = amplitude_spectrum(x.data(), span, dt);
  out.dominant_frequency_rad_s = peak_frequency(out.interface_spectrum);
  // The growth: a divergence, or a trip by a monitor of the motion (the energy indicator, the
  // instability detector, the command envelope and the stroke and force limits), which is how an
  // unstable test ends; a delay-limit trip stops it before anything grows, and the others (stop,
  // stale feedback, a fault) say nothing of the motion.
  static constexpr const char* kGrowthTrips[] = {"energy_injection", "instability", "stroke_limit", "force_limit", "velocity_limit",
                                                 "acceleration_limit"};
  const bool growth_trip = run.trip_time_s && std::find(std::begin(kGrowthTrips), std::end(kGrowthTrips), run.trip_reason) != std::end(kGrowthTrips);
  std::optional<double> growth_end = run.divergence_time_s;
  if (growth_trip && (!growth_end || *run.trip_time_s < *growth_end)) growth_end = run.trip_time_s;
  if (growth_end) {
    const std::size_t last = index_after(*growth_end);
    const std::size_t first = index_after(*growth_end - opt.growth_window_s);
    if (last >= first + 16) out.growth_frequency_rad_s = peak_frequency(amplitude_spectrum(x.data() + first, last - first, dt));
  }
  return {};
}

nlohmann::json evaluation_json(const RunRecord& run, const Evaluation& e) {
  const auto per_actuator = [&](double ActuatorEvaluation::*field) {
    if (e.actuators.empty()) return nlohmann::json(nullptr);
    if (e.actuators.size() == 1) return number_or_null(e.actuators[0].*field);
    nlohmann::json l = nlohmann::json::array();
    for (const ActuatorEvaluation& a : e.actuators) l.push_back(number_or_null(a.*field));
    return l;
  };
  nlohmann::json j;
  j["metrics"] = {{"J1_s", per_actuator(&ActuatorEvaluation::J1_s)}, {"J2", per_actuator(&ActuatorEvaluation::J2)},
                  {"J3", per_actuator(&ActuatorEvaluation::J3)},     {"J4", per_actuator(&ActuatorEvaluation::J4)},
                  {"J5", per_actuator(&ActuatorEvaluation::J5)},     {"J6", number_or_null(e.J6)},
                  {"J7", number_or_null(e.J7)},                      {"J8", number_or_null(e.J8)},
                  {"J9", number_or_null(e.J9)}};
  j["peak_displacement_error_ratio"] = per_actuator(&ActuatorEvaluation::peak_displacement_error_ratio);
  j["j6_j9_floors"] = {{"J6_J8", e.J6_J8_floor > 0 ? nlohmann::json(e.J6_J8_floor) : nlohmann::json(nullptr)},
                       {"J7_J9", e.J7_J9_floor > 0 ? nlohmann::json(e.J7_J9_floor) : nlohmann::json(nullptr)}};
  nlohmann::json floors = nlohmann::json::array();
  for (std::size_t f = 0; f < e.floors.size(); ++f)
    floors.push_back({{"floor", f + 1},
                      {"rms_error_ratio", number_or_null(e.floors[f].rms_error_ratio)},
                      {"peak_error_ratio", number_or_null(e.floors[f].peak_error_ratio)},
                      {"imposed_by_actuator", e.floors[f].imposed}});
  j["floors"] = floors;
  nlohmann::json ti = nlohmann::json::array();
  for (const ActuatorEvaluation& a : e.actuators) ti.push_back(a.tracking_indicator_m2.empty() ? 0.0 : a.tracking_indicator_m2.back());
  j["final_tracking_indicator_m2"] = e.actuators.empty() ? nlohmann::json(nullptr) : ti;
  j["dominant_frequency_rad_s"] = number_or_null(e.dominant_frequency_rad_s);
  j["growth_frequency_rad_s"] = number_or_null(e.growth_frequency_rad_s);
  j["omega_cr_rad_s"] = number_or_null(e.omega_cr_rad_s);
  j["growth_vs_omega_cr_ratio"] =
      e.growth_frequency_rad_s && e.omega_cr_rad_s ? number_or_null(*e.growth_frequency_rad_s / *e.omega_cr_rad_s) : nlohmann::json(nullptr);
  nlohmann::json trips = nlohmann::json::array();
  if (run.trip_time_s) trips.push_back({{"time_s", *run.trip_time_s}, {"reason", run.trip_reason}});
  j["trips"] = run.events_known ? trips : nlohmann::json(nullptr);
  j["divergence_time_s"] = number_or_null(run.divergence_time_s);
  j["reference"] = "the same excitation on the whole frame without delay (paper mode: Gui-lambda integration of the model, the specimen as modelled)";
  return j;
}

}  // namespace rths::sim
