#pragma once
// How good a test was, from its time histories: the vRTHS benchmark's criteria J1-J9 (Silva et
// al. 2020, F4_evaluation.m), Mercan & Ricles' tracking indicator, the spectrum of the interface
// displacement with its dominant frequency, and, for a run that diverged or tripped, the frequency
// of the growth before it, beside the limit's omega_cr (the paper's Table 6). The same figures
// whatever recorded the run (rths-sim's history.csv, and later a CAN log): docs/cli.md
// "rths-log evaluate" defines each.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "rths/limit/limit_artifact.hpp"
#include "rths/model/partition.hpp"
#include "rths/model/story.hpp"

namespace rths::sim {

// One run as evaluated: samples at a fixed step, every vector as long as time_s.
struct RunRecord {
  std::vector<double> time_s;
  std::vector<std::vector<double>> floors_m;     // [floor 1..F][sample], from the ground up
  std::vector<std::vector<double>> reference_m;  // the same excitation without delay; NaN where that run has no sample
  // The model's interface stories in story order, each as the floors whose displacement its
  // actuator imposes (imposed_floors(); a paper-mode run has them too, without actuators).
  std::vector<model::InterfaceFloors> interfaces;
  struct Actuator {
    std::vector<double> target_m, command_m, measured_m;  // x_t, x_c, x_m
    std::vector<double> delay_estimate_s;                 // the controller's estimate (empty: not recorded)
  };
  std::vector<double> ground_accel_mps2;  // empty: not recorded
  // The controller's energy indicator (rig and bus mode; empty: not recorded): injected energy in
  // the critical band since the start, and the last window's injected / dissipated (NaN: none yet).
  std::vector<double> energy_injected_J, energy_window_ratio;
  std::vector<Actuator> actuators;  // one per interface; empty for a paper-mode run
  std::optional<double> trip_time_s;
  std::string trip_reason;  // control::to_string(TripReason), "" when not tripped
  std::optional<double> divergence_time_s;
  bool events_known = true;  // false: nothing says whether the run tripped or diverged (trips: null)
};

// The run's first event: the trip or the divergence, whichever came first (none: the run had
// neither). The spectra stop there, and the report's time axes end 2 s after it.
inline std::optional<double> first_event_s(const RunRecord& run) {
  std::optional<double> event = run.divergence_time_s;
  if (run.trip_time_s && (!event || *run.trip_time_s < *event)) event = run.trip_time_s;
  return event;
}

struct EvaluationOptions {
  double max_lag_s = 0.0;                // J1 searches lags 0 .. this; 0: 50 samples (the benchmark's)
  std::optional<double> omega_cr_rad_s;  // the limit's, reported beside the growth frequency
  double growth_window_s = 2.0;          // the window before a divergence or trip whose spectrum gives the growth frequency
};

struct Spectrum {
  std::vector<double> omega_rad_s;  // 0 .. Nyquist
  std::vector<double> amplitude;    // one-sided, Hann-windowed, in the signal's unit
};

struct ActuatorEvaluation {
  double J1_s = 0.0;  // lag of the peak of corr(x_c, x_m), a whole number of samples
  double J2 = 0.0;    // RMS(x_m - x_t) / RMS(x_t)
  double J3 = 0.0;    // max|x_m - x_t| / max|x_t|
  double J4 = 0.0;    // RMS(x_m - ref) / RMS(ref), ref the reference's displacement at this interface
  double J5 = 0.0;    // max|x_m - ref| / max|ref|
  // The paper's Table 6: (max|x_m| - max|ref|) / max|ref|, the peaks' difference (signed).
  double peak_displacement_error_ratio = 0.0;
  std::vector<double> tracking_indicator_m2;  // TI(t) = (TA - A) / 2 (see evaluate())
};

struct FloorEvaluation {
  double rms_error_ratio = 0.0;   // RMS(x - ref) / RMS(ref)
  double peak_error_ratio = 0.0;  // max|x - ref| / max|ref|
  bool imposed = false;           // an actuator imposes it (its J4/J5 are the actuator's)
};

struct Evaluation {
  std::vector<ActuatorEvaluation> actuators;
  std::vector<FloorEvaluation> floors;
  // The benchmark's J6-J9: the floors no actuator imposes, from the ground up. J6, J8: RMS and
  // peak error of the first; J7, J9: of the second. Absent with fewer such floors.
  std::optional<double> J6, J7, J8, J9;
  int J6_J8_floor = 0, J7_J9_floor = 0;  // 1-based, 0 when absent
  Spectrum interface_spectrum;           // x_m of actuator 1 (paper mode: the interface floor)
  double dominant_frequency_rad_s = 0.0;
  std::optional<double> growth_frequency_rad_s;  // a run that diverged or tripped
  std::optional<double> omega_cr_rad_s;
};

// Preconditions: at least 4 samples at a fixed step; every series as long as time_s; at least one
// floor. Returns "" with `out` filled, or what is wrong with the record (a series of the wrong
// length, a step that is not fixed, a reference that is zero). Cost: O(n log n) for the spectra,
// O(n x lags) for J1.
//
//   J1: the lag k in 0 .. K maximising Pearson's correlation of x_c[0 .. n-k) and x_m[k .. n), as
//       the benchmark's corr(X_m(k:end), x(1:end-k+1)), in seconds.
//   TI: A_k = sum over i < k of (x_m,i+1 + x_m,i)(x_c,i+1 - x_c,i) / 2 (the area under x_m over
//       x_c), TA_k the same with x_c and x_m swapped, TI_k = (TA_k - A_k) / 2, the area the
//       synchronisation subspace plot (x_m against x_c) encloses, counter-clockwise positive:
//       positive and growing when the measured displacement lags the command (energy added).
//   The dominant frequency: the largest peak (parabolic between bins) of the Hann-windowed
//       spectrum of the interface displacement, zero-padded to a power of two, up to the first
//       trip or divergence; the growth frequency: the same over the growth window that ends at
//       the divergence, or at a trip by a monitor of the motion (energy indicator, instability
//       detector, command envelope, stroke or force limit); a delay-limit trip stops a run before
//       anything grows: none.
std::string evaluate(const RunRecord& run, const EvaluationOptions& opt, Evaluation& out);

// {"metrics": {"J1_s", "J2", ..., "J9"}, "peak_displacement_error_ratio", "floors": [...], "dominant_frequency_rad_s",
// "growth_frequency_rad_s", "omega_cr_rad_s", "trips": [...], "j6_j9_floors", "reference"}: a
// number per J where the run has one actuator, a list per actuator where it has several, null
// where the run has none (J1-J5 of a paper-mode run, J6-J9 without the floors).
nlohmann::json evaluation_json(const RunRecord& run, const Evaluation& e);

// The one-sided amplitude spectrum of s[0 .. n) sampled at dt: mean removed, Hann window,
// zero-padded to a power of two, amplitudes corrected for the window's gain (a sine of amplitude
// a shows a peak of about a). Empty for n < 4. Cost: O(N log N), N the padded length.
Spectrum amplitude_spectrum(const double* s, std::size_t n, double dt);

// The "evaluation" of a run's summary (rths-sim, rths-controller): evaluation_json() with the
// options of the limit it armed with, or {"error": why} when the record cannot be evaluated.
nlohmann::json evaluation_summary(const RunRecord& run, const limit::LimitArtifact* limit);

// Sets run.reference_m from the reference's floors per sample: sample k of the run against sample
// k of the reference (both at the run's tick from t = 0), NaN past the reference's end (a ramp
// home after the record). Precondition: run.floors_m sized, each vector of the floors' count.
void set_reference(RunRecord& run, const std::vector<Eigen::VectorXd>& floors);

// J1's search and the omega_cr to compare with, from the limit the run armed with (none: the
// benchmark's 50 samples). Lags run to 2 x the limit's largest delay (tau_cr, or the last stable
// interval's upper edge), so that a delay past the limit, the one that trips, is still found.
EvaluationOptions evaluation_options(const limit::LimitArtifact* limit);

// The interface floors of a model's actuators, in story order (model::interface_floors).
std::vector<model::InterfaceFloors> imposed_floors(const std::vector<model::Story>& stories);

}  // namespace rths::sim
