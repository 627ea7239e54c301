#pragma once
// Root loci against the delay: every closed-loop pole of the Pade forms (finite-dimensional),
// and, for all four methods, the pole of each inherent mode followed by continuation from
// tau = 0, with its equivalent damping ratio (the paper's Figs. 6-10).

#include <complex>
#include <vector>

#include "critical_delay.hpp"
#include "model_file.hpp"
#include "output_dir.hpp"

namespace rths::analysis {

struct LocusOptions {
  double dt_s = 0.0;        // discrete methods
  int pade_order = 1;
  double tau_max_s = 0.0;   // 0: 1.5 x the largest critical delay of the four methods
  int steps = 200;          // tau grid has steps + 1 points
};

struct ModeTrack {
  DelayModel method;
  int mode = 0;                          // 1-based
  std::vector<std::complex<double>> pole;  // per tau; NaN once the continuation is lost
};

struct LocusData {
  std::vector<double> tau_s;
  std::vector<std::vector<std::complex<double>>> continuous_pade_poles;  // per tau
  std::vector<std::vector<std::complex<double>>> discrete_pade_poles;    // per tau
  std::vector<ModeTrack> tracks;
  std::vector<CriticalDelayResult> critical;  // the four methods
  double dt_s = 0.0;
  int pade_order = 1;
};

LocusData compute_locus(const FrameModel& model, const LocusOptions& opt);

// CSV files (poles_continuous_pade.csv, poles_discrete_pade.csv, mode_tracks.csv, damping.csv),
// critical_delay.json and the gnuplot scripts for root_locus_s.png, root_locus_z.png, damping.png.
OutputFiles locus_outputs(const FrameModel& model, const LocusData& data);
// Names of the scripts among the outputs, to render after writing.
std::vector<std::string> locus_plot_scripts();

}  // namespace rths::analysis
