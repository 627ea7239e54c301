#include "uncertainty.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>

#include "frame_matrices.hpp"
#include "methods.hpp"
#include "plot.hpp"

namespace rths::analysis {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Uniform in (0, 1) from the generator's top 53 bits.
double uniform01(std::mt19937_64& g) { return (static_cast<double>(g() >> 11) + 0.5) * 0x1.0p-53; }

// Standard normal by Box-Muller (one of the pair).
double standard_normal(std::mt19937_64& g) {
  const double u1 = uniform01(g), u2 = uniform01(g);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

double draw(const Variation& v, std::mt19937_64& g) {
  switch (v.distribution) {
    case Variation::Distribution::normal: return v.a + v.b * standard_normal(g);
    case Variation::Distribution::uniform: return v.a + (v.b - v.a) * uniform01(g);
    case Variation::Distribution::lognormal: return v.a * std::exp(v.b * standard_normal(g));
  }
  return 1.0;
}

double median_factor(const Variation& v) { return v.distribution == Variation::Distribution::uniform ? 0.5 * (v.a + v.b) : v.a; }

const char* parameter_name(Variation::Parameter p) {
  switch (p) {
    case Variation::Parameter::mass: return "mass";
    case Variation::Parameter::stiffness: return "stiffness";
    case Variation::Parameter::damping: return "damping";
  }
  return "?";
}

const char* distribution_name(Variation::Distribution d) {
  switch (d) {
    case Variation::Distribution::normal: return "normal";
    case Variation::Distribution::uniform: return "uniform";
    case Variation::Distribution::lognormal: return "lognormal";
  }
  return "?";
}

double parse_number(const std::string& text, const std::string& spec, const char* what) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || !std::isfinite(v))
    throw std::invalid_argument("--vary " + spec + ": " + what + " '" + text + "' is not a finite number");
  return v;
}

// tau_cr as the distribution counts it: 0 unstable without delay, the search's limit when stable to it.
double counted_tau(const CriticalDelayResult& r) {
  if (r.unstable_without_delay) return 0.0;
  return r.found ? r.tau_cr_s : r.searched_tau_max_s;
}

std::vector<double> taus(const FrameModel& model, const std::vector<Variation>& v, const std::vector<double>& factors,
                         const std::vector<DelayModel>& methods) {
  CriticalDelayOptions opt;
  opt.trace_mode = false;
  const auto results = critical_delays(assemble_frame(varied_stories(model.stories, v, factors)), methods, model.integration.lambda, opt);
  std::vector<double> t;
  for (const CriticalDelayResult& r : results) t.push_back(counted_tau(r));
  return t;
}

std::string number(double v, int digits = 9) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

}  // namespace

Variation parse_variation(const std::string& spec, std::size_t stories) {
  Variation v;
  v.text = spec;
  const std::size_t eq = spec.find('='), dot = spec.find('.');
  if (spec.rfind("story", 0) != 0 || dot == std::string::npos || eq == std::string::npos || dot > eq)
    throw std::invalid_argument("--vary " + spec + ": expected storyN.PARAMETER=DISTRIBUTION, e.g. story2.stiffness=normal:1.0:0.10");
  const std::string n = spec.substr(5, dot - 5), param = spec.substr(dot + 1, eq - dot - 1), dist = spec.substr(eq + 1);
  if (n.empty() || n.find_first_not_of("0123456789") != std::string::npos || n.size() > 6)
    throw std::invalid_argument("--vary " + spec + ": the story '" + n + "' is not a story number (1 at the ground)");
  v.story = static_cast<std::size_t>(std::stoul(n));
  if (v.story < 1 || v.story > stories)
    throw std::invalid_argument("--vary " + spec + ": story " + n + " is not in the model (stories 1.." + std::to_string(stories) + ")");
  if (param == "mass") v.parameter = Variation::Parameter::mass;
  else if (param == "stiffness") v.parameter = Variation::Parameter::stiffness;
  else if (param == "damping") v.parameter = Variation::Parameter::damping;
  else throw std::invalid_argument("--vary " + spec + ": unknown parameter '" + param + "' (mass, stiffness or damping)");
  std::vector<std::string> parts;
  std::size_t at = 0;
  while (true) {
    const std::size_t c = dist.find(':', at);
    parts.push_back(dist.substr(at, c == std::string::npos ? std::string::npos : c - at));
    if (c == std::string::npos) break;
    at = c + 1;
  }
  if (parts.size() != 3)
    throw std::invalid_argument("--vary " + spec + ": the distribution is normal:MEAN:SD, uniform:LO:HI or lognormal:MEDIAN:S");
  if (parts[0] == "normal") v.distribution = Variation::Distribution::normal;
  else if (parts[0] == "uniform") v.distribution = Variation::Distribution::uniform;
  else if (parts[0] == "lognormal") v.distribution = Variation::Distribution::lognormal;
  else throw std::invalid_argument("--vary " + spec + ": unknown distribution '" + parts[0] + "' (normal, uniform or lognormal)");
  v.a = parse_number(parts[1], spec, v.distribution == Variation::Distribution::uniform ? "LO" : v.distribution == Variation::Distribution::normal ? "MEAN" : "MEDIAN");
  v.b = parse_number(parts[2], spec, v.distribution == Variation::Distribution::uniform ? "HI" : v.distribution == Variation::Distribution::normal ? "SD" : "S");
  switch (v.distribution) {
    case Variation::Distribution::normal:
      if (v.b < 0.0) throw std::invalid_argument("--vary " + spec + ": the standard deviation must be >= 0 (got " + parts[2] + ")");
      if (!(v.a > 0.0)) throw std::invalid_argument("--vary " + spec + ": the mean factor must be > 0 (got " + parts[1] + ")");
      break;
    case Variation::Distribution::uniform:
      if (!(v.a > 0.0) || v.b < v.a)
        throw std::invalid_argument("--vary " + spec + ": uniform:LO:HI needs 0 < LO <= HI (got " + parts[1] + ", " + parts[2] + ")");
      break;
    case Variation::Distribution::lognormal:
      if (!(v.a > 0.0)) throw std::invalid_argument("--vary " + spec + ": the median factor must be > 0 (got " + parts[1] + ")");
      if (v.b < 0.0) throw std::invalid_argument("--vary " + spec + ": S, the log standard deviation, must be >= 0 (got " + parts[2] + ")");
      break;
  }
  return v;
}

std::vector<model::Story> varied_stories(const std::vector<model::Story>& stories, const std::vector<Variation>& v,
                                         const std::vector<double>& factors) {
  std::vector<model::Story> s = stories;
  for (std::size_t i = 0; i < v.size(); ++i) {
    model::Story& st = s[v[i].story - 1];
    switch (v[i].parameter) {
      case Variation::Parameter::mass: st.mass_kg *= factors[i]; break;
      case Variation::Parameter::stiffness: st.stiffness_N_per_m *= factors[i]; break;
      case Variation::Parameter::damping: st.damping_Ns_per_m *= factors[i]; break;
    }
  }
  return s;
}

double quantile(const std::vector<double>& sorted, double p) {
  const double h = p * static_cast<double>(sorted.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(h));
  if (i + 1 >= sorted.size()) return sorted.back();
  return sorted[i] + (h - static_cast<double>(i)) * (sorted[i + 1] - sorted[i]);
}

double percentile_tau(const UncertaintyResult& r, double percentile) {
  std::vector<double> smallest(r.factors.size(), std::numeric_limits<double>::infinity());
  for (const MethodUncertainty& u : r.methods)
    for (std::size_t k = 0; k < smallest.size(); ++k) smallest[k] = std::min(smallest[k], u.tau_s[k]);
  std::sort(smallest.begin(), smallest.end());
  return quantile(smallest, percentile / 100.0);
}

void wilson_interval(std::size_t k, std::size_t n, double& lo, double& hi) {
  const double z = 1.959963984540054, nn = static_cast<double>(n), p = static_cast<double>(k) / nn;
  const double den = 1.0 + z * z / nn, centre = (p + z * z / (2.0 * nn)) / den;
  const double half = z * std::sqrt(p * (1.0 - p) / nn + z * z / (4.0 * nn * nn)) / den;
  lo = std::max(0.0, centre - half);
  hi = std::min(1.0, centre + half);
}

UncertaintyResult run_uncertainty(const FrameModel& model, const std::vector<Variation>& variations,
                                  const std::vector<DelayModel>& methods, const UncertaintyOptions& opt) {
  if (opt.samples == 0) throw std::invalid_argument("--samples must be >= 1");
  UncertaintyResult r;
  r.variations = variations;
  r.options = opt;
  std::mt19937_64 g(opt.seed);
  r.factors.assign(opt.samples, std::vector<double>(variations.size()));
  for (std::size_t k = 0; k < opt.samples; ++k)
    for (std::size_t i = 0; i < variations.size(); ++i) {
      const double f = draw(variations[i], g);
      if (!(f > 0.0))
        throw std::invalid_argument("--vary " + variations[i].text + ": sample " + std::to_string(k + 1) + " drew the factor " + number(f, 4) +
                                    " <= 0, which no story has: use a smaller SD, or lognormal");
      r.factors[k][i] = f;
    }
  r.methods.resize(methods.size());
  for (std::size_t m = 0; m < methods.size(); ++m) r.methods[m].method = methods[m], r.methods[m].tau_s.reserve(opt.samples);
  for (std::size_t k = 0; k < opt.samples; ++k) {
    std::vector<double> t;
    try {
      t = taus(model, variations, r.factors[k], methods);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("sample " + std::to_string(k + 1) + ": " + e.what());
    }
    for (std::size_t m = 0; m < methods.size(); ++m) r.methods[m].tau_s.push_back(t[m]);
  }
  // The worst case over the bounded variations' support.
  std::vector<std::size_t> bounded;
  for (std::size_t i = 0; i < variations.size(); ++i)
    if (variations[i].bounded()) bounded.push_back(i);
  const int levels = bounded.size() <= 4 ? 5 : 2;
  std::vector<double> worst(methods.size(), std::numeric_limits<double>::quiet_NaN());
  std::vector<std::vector<double>> worst_at(methods.size());
  if (!bounded.empty()) {
    std::size_t points = 1;
    for (std::size_t i = 0; i < bounded.size(); ++i) points *= static_cast<std::size_t>(levels);
    for (std::size_t p = 0; p < points; ++p) {
      std::vector<double> f(variations.size());
      for (std::size_t i = 0; i < variations.size(); ++i) f[i] = median_factor(variations[i]);
      std::size_t code = p;
      for (const std::size_t i : bounded) {
        const auto level = static_cast<double>(code % static_cast<std::size_t>(levels));
        code /= static_cast<std::size_t>(levels);
        f[i] = variations[i].a + (variations[i].b - variations[i].a) * level / (levels - 1);
      }
      const std::vector<double> t = taus(model, variations, f, methods);
      for (std::size_t m = 0; m < methods.size(); ++m)
        if (!(t[m] >= worst[m])) worst[m] = t[m], worst_at[m] = f;
    }
  }
  // The sensitivities at the nominal model, one variation at a time.
  CriticalDelayOptions nominal_opt;
  nominal_opt.trace_mode = false;
  const auto nominal = critical_delays(assemble_frame(model.stories), methods, model.integration.lambda, nominal_opt);
  for (std::size_t m = 0; m < methods.size(); ++m) {
    r.methods[m].nominal_tau_s = counted_tau(nominal[m]);
    for (const Variation& v : variations) {
      const auto frame_at = [&](double q) { return assemble_frame(varied_stories(model.stories, {v}, {q})); };
      r.methods[m].dtau_dlog_p.push_back(tau_cr_sensitivity(frame_at, methods[m], model.integration.lambda, nominal[m]));
    }
  }
  for (std::size_t m = 0; m < methods.size(); ++m) {
    MethodUncertainty& u = r.methods[m];
    std::vector<double> s = u.tau_s;
    std::sort(s.begin(), s.end());
    double sum = 0.0;
    for (const double x : s) sum += x;
    u.mean = sum / static_cast<double>(s.size());
    double ss = 0.0;
    for (const double x : s) ss += (x - u.mean) * (x - u.mean);
    u.std = s.size() > 1 ? std::sqrt(ss / static_cast<double>(s.size() - 1)) : 0.0;
    u.p01 = quantile(s, 0.01), u.p05 = quantile(s, 0.05), u.p50 = quantile(s, 0.5), u.min = s.front();
    u.below = static_cast<std::size_t>(std::lower_bound(s.begin(), s.end(), opt.delay_s) - s.begin());
    u.p_below = static_cast<double>(u.below) / static_cast<double>(s.size());
    wilson_interval(u.below, s.size(), u.ci95_lo, u.ci95_hi);
    u.worst_case_tau_s = worst[m];
    u.worst_case_factors = worst_at[m];
  }
  return r;
}

nlohmann::json uncertainty_document(const FrameModel& model, const UncertaintyResult& r) {
  nlohmann::json doc = provenance_json("rths-analyze", &model);
  doc["model"] = model_to_json(model);
  doc["samples"] = r.options.samples;
  doc["seed"] = r.options.seed;
  doc["variations"] = nlohmann::json::array();
  for (const Variation& v : r.variations)
    doc["variations"].push_back({{"spec", v.text}, {"parameter", "story" + std::to_string(v.story) + "." + parameter_name(v.parameter)},
                                 {"distribution", distribution_name(v.distribution)}, {"a", v.a}, {"b", v.b}});
  doc["counting"] = "a sample unstable without delay counts tau_cr = 0; one stable up to the search's limit counts that limit";
  doc["methods"] = nlohmann::json::array();
  for (const MethodUncertainty& u : r.methods) {
    nlohmann::json b;
    b["method"] = u.method.method_name();
    b["tau_cr_s"] = {{"mean", u.mean}, {"std", u.std}, {"p01", u.p01}, {"p05", u.p05}, {"p50", u.p50}, {"min", u.min}};
    if (r.options.delay_s > 0.0)
      b["probability_below"] = {{"delay_s", r.options.delay_s}, {"below", u.below}, {"p", u.p_below}, {"ci95", {u.ci95_lo, u.ci95_hi}},
                                {"interval", "Wilson score, 95 %"}};
    else b["probability_below"] = nullptr;
    if (std::isnan(u.worst_case_tau_s)) b["worst_case"] = nullptr;
    else b["worst_case"] = {{"tau_cr_s", u.worst_case_tau_s}, {"factors", u.worst_case_factors},
                            {"over", "the bounded variations' support on a grid (5 levels each up to 4, the corners beyond), the others at their median"}};
    b["nominal_tau_cr_s"] = u.nominal_tau_s;
    b["sensitivities"] = nlohmann::json::array();
    for (std::size_t i = 0; i < r.variations.size(); ++i) {
      const Variation& v = r.variations[i];
      b["sensitivities"].push_back({{"parameter", "story" + std::to_string(v.story) + "." + parameter_name(v.parameter)},
                                    {"dtau_cr_dlog_p_s", u.dtau_dlog_p[i] ? nlohmann::json(*u.dtau_dlog_p[i]) : nlohmann::json(nullptr)}});
    }
    doc["methods"].push_back(b);
  }
  doc["sensitivity"] = "d tau_cr / d log p at the nominal model, from the crossing condition (docs/cli.md)";
  if (r.methods.size() == 1)
    for (const char* k : {"method", "tau_cr_s", "probability_below", "worst_case", "nominal_tau_cr_s", "sensitivities"})
      doc[k] = doc["methods"][0][k];
  return doc;
}

std::string uncertainty_table(const FrameModel& model, const UncertaintyResult& r) {
  std::ostringstream out;
  out << "model " << model.name << " (" << model.source << "): " << r.options.samples << " samples, seed " << r.options.seed << "; varied:";
  for (const Variation& v : r.variations) out << " " << v.text;
  out << "\n";
  char line[320];
  std::snprintf(line, sizeof line, "%-17s %10s %10s %10s %10s %10s %10s %26s %12s\n", "method", "mean [ms]", "std [ms]", "p01 [ms]",
                "p05 [ms]", "p50 [ms]", "min [ms]", "P(tau_cr < delay) [95 %]", "worst [ms]");
  out << line;
  for (const MethodUncertainty& u : r.methods) {
    char p[64] = "-", w[32] = "-";
    if (r.options.delay_s > 0.0) std::snprintf(p, sizeof p, "%.4f [%.4f, %.4f]", u.p_below, u.ci95_lo, u.ci95_hi);
    if (!std::isnan(u.worst_case_tau_s)) std::snprintf(w, sizeof w, "%.4f", u.worst_case_tau_s * 1e3);
    std::snprintf(line, sizeof line, "%-17s %10.4f %10.4f %10.4f %10.4f %10.4f %10.4f %26s %12s\n", u.method.method_name().c_str(),
                  u.mean * 1e3, u.std * 1e3, u.p01 * 1e3, u.p05 * 1e3, u.p50 * 1e3, u.min * 1e3, p, w);
    out << line;
  }
  if (r.options.delay_s > 0.0) out << "delay: " << number(r.options.delay_s * 1e3, 6) << " ms\n";
  out << "at the nominal model, d tau_cr / d log p [ms]:\n";
  for (const MethodUncertainty& u : r.methods) {
    std::snprintf(line, sizeof line, "%-17s tau_cr %.4f ms", u.method.method_name().c_str(), u.nominal_tau_s * 1e3);
    out << line;
    for (std::size_t i = 0; i < r.variations.size(); ++i) {
      const Variation& v = r.variations[i];
      out << "  story" << v.story << "." << parameter_name(v.parameter) << " ";
      if (u.dtau_dlog_p[i]) {
        std::snprintf(line, sizeof line, "%+.4f", *u.dtau_dlog_p[i] * 1e3);
        out << line;
      } else {
        out << "-";
      }
    }
    out << "\n";
  }
  return out.str();
}

OutputFiles uncertainty_outputs(const FrameModel& model, const UncertaintyResult& r) {
  OutputFiles files;
  files.emplace_back("uncertainty.json", uncertainty_document(model, r).dump(2) + "\n");
  std::ostringstream samples;
  samples.precision(12);
  samples << "sample";
  for (const Variation& v : r.variations) samples << ",story" << v.story << "_" << parameter_name(v.parameter) << "_factor";
  for (const MethodUncertainty& u : r.methods) samples << "," << u.method.method_name() << "_tau_cr_s";
  samples << "\n";
  for (std::size_t k = 0; k < r.factors.size(); ++k) {
    samples << k + 1;
    for (const double f : r.factors[k]) samples << ',' << f;
    for (const MethodUncertainty& u : r.methods) samples << ',' << u.tau_s[k];
    samples << "\n";
  }
  files.emplace_back("uncertainty_samples.csv", samples.str());
  // Histogram: 40 bins over [min, max] of every method together; the empirical CDF per method.
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const MethodUncertainty& u : r.methods)
    for (const double t : u.tau_s) lo = std::min(lo, t), hi = std::max(hi, t);
  const int bins = 40;
  const double width = hi > lo ? (hi - lo) / bins : 1e-6;
  std::ostringstream hist, cdf;
  hist.precision(10), cdf.precision(10);
  hist << "bin_low_ms,bin_high_ms";
  cdf << "cdf";  // row k: (k + 1) / N and each method's k-th smallest tau_cr
  for (const MethodUncertainty& u : r.methods) cdf << "," << u.method.method_name() << "_tau_cr_ms";
  cdf << "\n";
  for (const MethodUncertainty& u : r.methods) hist << "," << u.method.method_name() << "_count";
  hist << "\n";
  std::vector<std::vector<std::size_t>> counts(r.methods.size(), std::vector<std::size_t>(bins, 0));
  std::vector<std::vector<double>> sorted;
  for (std::size_t m = 0; m < r.methods.size(); ++m) {
    for (const double t : r.methods[m].tau_s) counts[m][std::min<std::size_t>(bins - 1, static_cast<std::size_t>((t - lo) / width))]++;
    sorted.push_back(r.methods[m].tau_s);
    std::sort(sorted.back().begin(), sorted.back().end());
  }
  const std::size_t n = r.factors.size();
  for (std::size_t k = 0; k < n; ++k) {
    cdf << static_cast<double>(k + 1) / static_cast<double>(n);
    for (const auto& s : sorted) cdf << ',' << s[k] * 1e3;
    cdf << "\n";
  }
  for (int b = 0; b < bins; ++b) {
    hist << (lo + b * width) * 1e3 << ',' << (lo + (b + 1) * width) * 1e3;
    for (std::size_t m = 0; m < r.methods.size(); ++m) hist << ',' << counts[m][static_cast<std::size_t>(b)];
    hist << "\n";
  }
  files.emplace_back("uncertainty_histogram.csv", hist.str());
  files.emplace_back("uncertainty_cdf.csv", cdf.str());
  const std::string delay_line =
      r.options.delay_s > 0.0 ? "set arrow from " + number(r.options.delay_s * 1e3) + ", graph 0 to " + number(r.options.delay_s * 1e3) +
                                    ", graph 1 nohead dt 2 lw 1.5 lc rgb 'red'\nset label 'planned delay " + number(r.options.delay_s * 1e3, 4) +
                                    " ms' at " + number(r.options.delay_s * 1e3) + ", graph 0.95 offset 0.5,0 tc rgb 'red'\n"
                              : "";
  const std::string title = model.name + ": tau_cr over " + std::to_string(r.options.samples) + " samples (seed " +
                            std::to_string(r.options.seed) + ")";
  std::string h = "set datafile separator ','\nset style data histograms\nset style histogram clustered gap 0\n"
                  "set style fill solid 0.6 border -1\nset xlabel 'critical delay tau_cr [ms]'\nset ylabel 'samples per bin'\n"
                  "set grid ytics\nset key top right\nset title " + gp_quote(title) + "\n" + delay_line + "plot ";
  for (std::size_t m = 0; m < r.methods.size(); ++m)
    h += (m ? ", " : "") + std::string("'uncertainty_histogram.csv' skip 1 using (($1+$2)/2):") + std::to_string(3 + m) +
         " with steps lw 2 title " + gp_quote(r.methods[m].method.method_name());
  files.emplace_back("uncertainty_histogram.gp", gp_png_and_svg("uncertainty_histogram", 900, 550, 11, h + "\n"));
  std::string c = "set datafile separator ','\nset xlabel 'critical delay tau_cr [ms]'\nset ylabel 'empirical CDF: P(tau_cr <= x)'\n"
                  "set yrange [0:1]\nset grid\nset key bottom right\nset title " + gp_quote(title) + "\n" + delay_line + "plot ";
  for (std::size_t m = 0; m < r.methods.size(); ++m)
    c += (m ? ", " : "") + std::string("'uncertainty_cdf.csv' skip 1 using ") + std::to_string(2 + m) + ":1 with steps lw 2 title " +
         gp_quote(r.methods[m].method.method_name());
  files.emplace_back("uncertainty_cdf.gp", gp_png_and_svg("uncertainty_cdf", 900, 550, 11, c + "\n"));
  return files;
}

std::vector<std::string> uncertainty_plot_scripts() { return {"uncertainty_histogram.gp", "uncertainty_cdf.gp"}; }

}  // namespace rths::analysis
