// The ground-motion CSV reader (host_sim/src/excitation.hpp) on arbitrary text. A bad file may
// only ever raise ExcitationError naming the file; a record it accepts must be what the
// controller can run: at least 2 finite samples on a positive, finite step, which then scales to
// a PGA and resamples without error.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "excitation.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  rths::sim::GroundMotion m;
  try {
    m = rths::sim::parse_ground_motion_csv(text, "fuzz.csv");
  } catch (const rths::sim::ExcitationError& e) {
    RTHS_FUZZ_CHECK(e.source() == "fuzz.csv");
    RTHS_FUZZ_CHECK(std::string_view(e.what()).substr(0, 8) == "fuzz.csv");
    return 0;
  }
  RTHS_FUZZ_CHECK(m.accel_mps2.size() >= 2);
  RTHS_FUZZ_CHECK(std::isfinite(m.dt_s) && m.dt_s > 0.0);
  for (const double a : m.accel_mps2) RTHS_FUZZ_CHECK(std::isfinite(a));
  RTHS_FUZZ_CHECK(std::isfinite(m.duration_s()));
  if (m.pga_mps2() > 0.0) {
    const rths::sim::GroundMotion scaled = rths::sim::scale_to_pga(m, 0.5);
    RTHS_FUZZ_CHECK(std::fabs(scaled.pga_mps2() - 0.5 * rths::sim::kStandardGravity) <= 1e-12);
  }
  // Resampling to a run's tick is bounded: only records short enough in ticks are tried.
  const double dt_run = 1.0 / 2048.0;
  if (m.duration_s() >= dt_run && m.duration_s() / dt_run < 1e5) {
    const rths::sim::GroundMotion r = rths::sim::resample(m, dt_run);
    for (const double a : r.accel_mps2) RTHS_FUZZ_CHECK(std::isfinite(a));
  }
  return 0;
}
