#pragma once
// The documented range of every numeric option and model value (docs/cli.md, "Value ranges"), and
// the one check that refuses a value outside it by name. A value given is never replaced by a
// default: outside its range it is an error (exit 2) naming the option or the model key.
// Shared by rths-analyze, rths-sim, rths-controller and rths-actuator, and by the model reader.

#include <stdexcept>
#include <string>
#include <string_view>

namespace rths::analysis {

// [lo, hi], or (lo, hi] when lo_open (a quantity that must be > 0 but may be tiny, e.g. a scale).
struct ValueRange {
  double lo = 0.0;
  double hi = 0.0;
  bool lo_open = false;
  const char* unit = "";  // appended to the bounds in messages: "s", "kg", "" for a ratio
};

// Model values (model files, and the values the design search may choose).
inline constexpr ValueRange kMassRange{1e-6, 1e9, false, "kg"};
inline constexpr ValueRange kStiffnessRange{1e-6, 1e13, false, "N/m"};
// Given or derived. Wide: a damper specimen on a soft story is heavily overdamped (c = 2000 N s/m
// on 1 kg and 1000 N/m is 31.6), and a pure damper more so.
inline constexpr ValueRange kDampingRatioRange{1e-6, 1e6, false, ""};
inline constexpr ValueRange kLambdaRange{1.0, 100.0, false, ""};        // Gui-lambda

// Time step of an integration or a control tick: 1 us (the finest tick analysed) to 1 s.
inline constexpr ValueRange kTimeStepRange{1e-6, 1.0, false, "s"};

// Options.
inline constexpr ValueRange kScaleGRange{0.0, 10.0, true, "g"};           // target PGA
inline constexpr ValueRange kLocusTauMaxRange{0.0, 10.0, true, "s"};      // locus --tau-max-s
inline constexpr ValueRange kRigLoopTauMaxRange{0.0, 0.5, true, "s"};     // critical-delay --tau-max-s (rig loop)
inline constexpr ValueRange kDesignTargetTauRange{0.0, 1.0, true, "s"};   // the tau_cr search ends at 1 s
inline constexpr ValueRange kSweepRatioRange{1e-3, 1e3, false, ""};       // A = w_P / w_N
inline constexpr ValueRange kSweepOmegaRange{1e-3, 1e5, false, "rad/s"};  // w_N
inline constexpr ValueRange kSweepMassRatioRange{1e-6, 1e6, false, ""};   // m_P / m_N
inline constexpr ValueRange kForceLsbRange{1e-6, 1e3, false, "N"};        // +-33 mN .. +-33 MN in 16 bits
inline constexpr ValueRange kDisplacementLsbRange{1e-9, 1e-3, false, "m"};  // +-33 um .. +-33 m
// The actuator's pure delay: a transfer system slower than 1 s is no real-time test.
inline constexpr ValueRange kActuatorDelayRange{0.0, 1.0, false, "s"};
inline constexpr ValueRange kActuatorTimeConstantRange{0.0, 1.0, false, "s"};  // first-order servo lag
// The model file's [actuator] (model::Actuator): a servo lag or valve time constant, the oil
// column's natural frequency and damping ratio.
inline constexpr ValueRange kServoTimeConstantRange{0.0, 1.0, true, "s"};
inline constexpr ValueRange kOilColumnFrequencyRange{0.01, 1e4, false, "Hz"};
inline constexpr ValueRange kOilColumnDampingRange{1e-3, 100.0, false, ""};
// Test-rig faults and sensor models (rths-actuator).
inline constexpr ValueRange kRunTimeRange{0.0, 1e6, false, "s"};        // a moment of the run (--stuck-at ...)
inline constexpr ValueRange kFrameRateRange{0.0, 1.0, false, ""};       // a fraction of the frames
inline constexpr ValueRange kDisplacementNoiseRange{0.0, 1.0, false, "m"};
inline constexpr ValueRange kForceNoiseRange{0.0, 1e9, false, "N"};

// A value out of its range (exit 2 in every program: each catches std::invalid_argument as bad input).
class ValueRangeError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// True for a finite value inside r (NaN and infinities never are).
bool in_range(double value, const ValueRange& r);

// "" when value is in r, else "NAME must be in [LO, HI] UNIT (got VALUE)": NAME is the option
// ("--dt") or the model key ("story[2].mass_kg").
std::string range_error(std::string_view name, double value, const ValueRange& r);

// Returns value when it is in r; throws ValueRangeError(range_error(...)) otherwise.
double require_in_range(std::string_view name, double value, const ValueRange& r);

// The bounds as written in messages and docs: "[1e-06, 1] s", "(0, 10] g".
std::string describe(const ValueRange& r);

}  // namespace rths::analysis
