#include "excitation_tick.hpp"

#include <cstdio>

namespace rths::sim {

std::string excitation_tick_error(const std::string& spec, double tick_s) {
  if (spec != "sine-sweep") return {};
  const double largest = 1.0 / (kMinSamplesPerPeriod * kSineSweepEndHz);
  if (tick_s <= largest) return {};
  char text[300];
  std::snprintf(text, sizeof text,
                "the tick of %g s (--dt, or the model's dt_s) is too coarse for the sine sweep: it reaches %g Hz, which needs at least %g samples per "
                "period, a tick of at most %g s",
                tick_s, kSineSweepEndHz, kMinSamplesPerPeriod, largest);
  return text;
}

}  // namespace rths::sim
