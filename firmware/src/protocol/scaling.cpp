#include "rths/protocol/scaling.hpp"

#include <cmath>
#include <cstdint>

namespace rths::protocol {

bool is_valid(const Scaling& scaling) {
  return std::isfinite(scaling.displacement_lsb_m) && scaling.displacement_lsb_m > 0.0 &&
         std::isfinite(scaling.force_lsb_n) && scaling.force_lsb_n > 0.0;
}

Quantized quantize(double value, double lsb, unsigned bits) {
  const double steps = value / lsb;
  if (!std::isfinite(steps)) {
    if (std::isnan(steps)) return {0, true};
    return {steps > 0.0 ? field_max(bits) : field_min(bits), true};
  }
  const double rounded = steps >= 0.0 ? std::floor(steps + 0.5) : std::ceil(steps - 0.5);
  const auto hi = static_cast<double>(field_max(bits));
  const auto lo = static_cast<double>(field_min(bits));
  if (rounded > hi) return {field_max(bits), true};
  if (rounded < lo) return {field_min(bits), true};
  return {static_cast<std::int32_t>(rounded), false};
}

Quantized quantize(float value, double lsb, unsigned bits) {
  return quantize(static_cast<double>(value), lsb, bits);
}

}  // namespace rths::protocol
