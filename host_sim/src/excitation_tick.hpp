#pragma once
// Whether a run's tick can carry the generated excitation at all. The sine sweep is sampled at
// the tick (load_run_excitation), so a coarse tick aliases its upper frequencies into a slow wave
// and the run reports on a motion that was never asked for (--dt 1: "stable"). A record file
// sampled more finely than the tick is refused by load_run_excitation itself.

#include <string>

#include "excitation.hpp"

namespace rths::sim {

// The sweep "sine-sweep" names ends at its highest frequency.
inline constexpr double kSineSweepEndHz = kRunSineSweep.f1_hz;
// Samples per period of the sweep's highest frequency that the tick must give at least: 10 keeps
// the peak of a sampled sine within 5 % of the true one (cos(pi / 10) = 0.95).
inline constexpr double kMinSamplesPerPeriod = 10.0;

// "" when the tick suits the excitation `spec` (--excitation), else the error naming --dt, the
// tick, the largest tick allowed and the rule.
std::string excitation_tick_error(const std::string& spec, double tick_s);

}  // namespace rths::sim
