#pragma once
// The ground-motion options of every program that runs a test (rths-sim emulate, rths-controller,
// rths-actuator): --excitation sine-sweep|RECORD, --scale-g G and --record-units U, checked and
// loaded the same way everywhere. Header-only: the programs link CLI11, the libraries do not.

#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>

#include "excitation_tick.hpp"
#include "record_file.hpp"
#include "value_range.hpp"

namespace rths::sim {

struct ExcitationOptions {
  std::string spec;    // "sine-sweep" or the record's path
  double scale_g = 0.0;
  std::string units;   // --record-units, "" when not given
};

inline void add_excitation_options(CLI::App& app, ExcitationOptions& o, bool required = true) {
  CLI::Option* e = app.add_option("--excitation", o.spec,
                 "sine-sweep (0.15 g, 1 -> 10 Hz at 0.45 Hz/s) or a record: the project's CSV time_s,accel_g, a PEER "
                 "NGA .AT2 file, or two columns time and acceleration (then --record-units)");
  if (required) e->required();
  app.add_option("--scale-g", o.scale_g, "Scale the record to this peak ground acceleration [g]");
  app.add_option("--record-units", o.units,
                 "g | m/s2 | cm/s2: the acceleration units of a two-column record (a CSV or .AT2 file says its own)");
}

// The run's excitation at its tick. Throws std::invalid_argument for a bad option (named) and
// ExcitationError for a record that cannot be read or does not suit the tick.
inline GroundMotion load_excitation(const CLI::App& app, const ExcitationOptions& o, double tick_s) {
  if (app.count("--scale-g") > 0) analysis::require_in_range("--scale-g", o.scale_g, analysis::kScaleGRange);
  RecordReadOptions read;
  if (app.count("--record-units") > 0) {
    if (const std::string e = parse_accel_units("--record-units", o.units, read.units); !e.empty()) throw std::invalid_argument(e);
    if (o.spec == "sine-sweep") throw std::invalid_argument("--record-units is for a record file, not the sine sweep");
  }
  if (const std::string e = excitation_tick_error(o.spec, tick_s); !e.empty()) throw std::invalid_argument(e);
  return load_run_excitation(o.spec, tick_s, o.scale_g, read);
}

}  // namespace rths::sim
