#include "partitions.hpp"

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "frame_matrices.hpp"
#include "methods.hpp"
#include "plot.hpp"
#include "rths/model/partition.hpp"

namespace rths::analysis {
namespace {

using model::Substructure;

// The roles of a candidate, as stories (only the roles matter to the rule).
std::vector<model::Story> roles(std::size_t n, const std::vector<std::size_t>& stories, const std::vector<std::size_t>& floors) {
  std::vector<model::Story> s(n);
  for (const std::size_t i : stories) s[i - 1].force_from = Substructure::physical;
  for (const std::size_t j : floors) s[j - 1].mass_from = Substructure::physical;
  return s;
}

bool runnable(std::size_t n, const Partition& p) {
  const std::vector<model::Story> s = roles(n, p.physical_stories, p.physical_floors);
  return model::check_partition(s.data(), s.size()).ok();
}

// Every subset of `eligible` floors with `stories`, each checked by the rule.
void add_with_floors(std::size_t n, const std::vector<std::size_t>& stories, std::vector<Partition>& out) {
  std::vector<std::size_t> eligible;  // floor j: story j and the story above it (if any) physical
  for (const std::size_t j : stories)
    if (j == n || std::binary_search(stories.begin(), stories.end(), j + 1)) eligible.push_back(j);
  for (std::size_t mask = 0; mask < (std::size_t{1} << eligible.size()); ++mask) {
    Partition p;
    p.physical_stories = stories;
    for (std::size_t b = 0; b < eligible.size(); ++b)
      if ((mask >> b) & 1U) p.physical_floors.push_back(eligible[b]);
    if (!runnable(n, p)) continue;
    if (p.physical_floors.empty()) p.kind = stories.size() == 1 ? "tested column" : "tested columns";
    else if (p.physical_floors.size() == stories.size() && stories.back() == n && stories.back() - stories.front() + 1 == stories.size())
      p.kind = "top block";
    else p.kind = "physical stories";
    out.push_back(std::move(p));
  }
}

std::string story_list(const std::vector<std::size_t>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    // Runs of consecutive stories as a range: 48-50.
    std::size_t j = i;
    while (j + 1 < v.size() && v[j + 1] == v[j] + 1) ++j;
    s += (s.empty() ? "" : ",") + std::to_string(v[i]);
    if (j > i) s += "-" + std::to_string(v[j]);
    i = j;
  }
  return s;
}

// The partition as a reader names it: "top block 48-50", "tested column 3".
std::string label(const Partition& p) {
  std::string s = p.kind;
  s += " ";
  s += story_list(p.physical_stories);
  if (p.kind == "physical stories") s += " (floors " + (p.physical_floors.empty() ? std::string("none") : story_list(p.physical_floors)) + ")";
  return s;
}

double ranking_tau(const CriticalDelayResult& r) {
  if (r.unstable_without_delay) return 0.0;
  return r.found ? r.tau_cr_s : r.searched_tau_max_s;
}

}  // namespace

std::vector<Partition> runnable_partitions(std::size_t n, std::size_t max_physical) {
  std::vector<Partition> out;
  if (n == 0) return out;
  if (max_physical == 0) {
    for (std::size_t k = 2; k <= n; ++k) {  // stories k..n with their floors: the block rests on floor k - 1
      Partition p;
      p.physical_stories.resize(n - k + 1);
      std::iota(p.physical_stories.begin(), p.physical_stories.end(), k);
      p.physical_floors = p.physical_stories;
      p.kind = "top block";
      if (runnable(n, p)) out.push_back(std::move(p));
    }
    for (std::size_t i = 1; i <= n; ++i) {
      Partition p;
      p.physical_stories = {i};
      p.kind = "tested column";
      if (runnable(n, p)) out.push_back(std::move(p));
    }
    return out;
  }
  // Every set of 1..K physical stories (combinations in lexicographic order), with its floors.
  for (std::size_t k = 1; k <= std::min(max_physical, n); ++k) {
    std::vector<std::size_t> c(k);
    std::iota(c.begin(), c.end(), 1);
    while (true) {
      add_with_floors(n, c, out);
      std::size_t i = k;
      while (i > 0 && c[i - 1] == n - k + i) --i;
      if (i == 0) break;
      ++c[i - 1];
      for (std::size_t j = i; j < k; ++j) c[j] = c[j - 1] + 1;
    }
  }
  return out;
}

std::vector<model::Story> with_partition(const std::vector<model::Story>& stories, const Partition& p) {
  std::vector<model::Story> s = stories;
  for (model::Story& st : s) st.force_from = st.mass_from = Substructure::numerical;
  for (const std::size_t i : p.physical_stories) s[i - 1].force_from = Substructure::physical;
  for (const std::size_t j : p.physical_floors) s[j - 1].mass_from = Substructure::physical;
  return s;
}

std::vector<PartitionResult> analyse_partitions(const FrameModel& model, const std::vector<Partition>& partitions,
                                                const std::vector<DelayModel>& methods, const CriticalDelayOptions& opt) {
  std::vector<PartitionResult> rows;
  rows.reserve(partitions.size());
  for (std::size_t i = 0; i < partitions.size(); ++i) {
    if (opt.progress) opt.progress(static_cast<double>(i) / static_cast<double>(partitions.size()), label(partitions[i]));
    PartitionResult r;
    r.partition = partitions[i];
    CriticalDelayOptions one = opt;
    one.progress = nullptr;
    try {
      r.results = critical_delays(assemble_frame(with_partition(model.stories, partitions[i])), methods, model.integration.lambda, one);
      r.ranking_tau_s = ranking_tau(r.results.front());
      for (const CriticalDelayResult& x : r.results) r.ranking_tau_s = std::min(r.ranking_tau_s, ranking_tau(x));
    } catch (const std::invalid_argument& e) {
      r.error = e.what();  // outside the verified range: this partition is not answered, the others are
    }
    rows.push_back(std::move(r));
  }
  // Rank 1 tolerates the largest delay; equal delays keep the enumeration's order.
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i].error.empty()) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return rows[a].ranking_tau_s > rows[b].ranking_tau_s; });
  for (std::size_t k = 0; k < order.size(); ++k) rows[order[k]].rank = static_cast<int>(k + 1);
  return rows;
}

nlohmann::json partitions_document(const FrameModel& model, const std::vector<PartitionResult>& rows) {
  nlohmann::json doc = provenance_json("rths-analyze", &model);
  doc["model"] = model_to_json(model);
  doc["ranking"] = "rank 1 tolerates the largest delay: the smallest tau_cr of the methods run (a method stable up to its "
                   "searched limit counts that limit)";
  doc["partitions"] = nlohmann::json::array();
  const std::size_t n = model.stories.size();
  for (const PartitionResult& r : rows) {
    nlohmann::json p;
    p["physical_stories"] = r.partition.physical_stories;
    p["physical_floors"] = r.partition.physical_floors;
    std::vector<std::size_t> numerical;
    for (std::size_t j = 1; j <= n; ++j)
      if (!std::binary_search(r.partition.physical_floors.begin(), r.partition.physical_floors.end(), j)) numerical.push_back(j);
    p["floors"] = {{"numerical", numerical}, {"physical", r.partition.physical_floors}};
    p["kind"] = r.partition.kind;
    p["label"] = label(r.partition);
    p["results"] = nlohmann::json::array();
    for (const CriticalDelayResult& x : r.results) p["results"].push_back(result_to_json(x));
    p["rank"] = r.error.empty() ? nlohmann::json(r.rank) : nlohmann::json(nullptr);
    p["ranking_tau_s"] = r.error.empty() ? nlohmann::json(r.ranking_tau_s) : nlohmann::json(nullptr);
    if (!r.error.empty()) p["error"] = r.error;
    doc["partitions"].push_back(p);
  }
  return doc;
}

std::string partitions_table(const FrameModel& model, const std::vector<PartitionResult>& rows) {
  std::ostringstream out;
  char line[512];
  std::snprintf(line, sizeof line, "model %s (%s): %zu stories, %zu partitions; rank 1 tolerates the largest delay\n",
                model.name.c_str(), model.source.c_str(), model.stories.size(), rows.size());
  out << line;
  std::snprintf(line, sizeof line, "%4s  %-34s", "rank", "partition (physical stories)");
  out << line;
  const PartitionResult* first = nullptr;
  for (const PartitionResult& r : rows)
    if (r.error.empty()) first = first ? first : &r;
  if (first != nullptr)
    for (const CriticalDelayResult& x : first->results) {
      std::snprintf(line, sizeof line, " %18s", (x.method.method_name() + " [ms]").c_str());
      out << line;
    }
  out << "  omega_cr [rad/s], critical mode (first method)\n";
  for (const PartitionResult& r : rows) {
    std::snprintf(line, sizeof line, "%4s  %-34s", r.error.empty() ? std::to_string(r.rank).c_str() : "-", label(r.partition).c_str());
    out << line;
    if (!r.error.empty()) {
      out << "  not analysed: " << r.error << "\n";
      continue;
    }
    for (const CriticalDelayResult& x : r.results) {
      if (x.unstable_without_delay) std::snprintf(line, sizeof line, " %18s", "0 (unstable)");
      else if (!x.found) std::snprintf(line, sizeof line, " %18s", "none");
      else std::snprintf(line, sizeof line, " %18.4f", x.tau_cr_s * 1e3);
      out << line;
    }
    const CriticalDelayResult& x = r.results.front();
    if (x.found && !x.unstable_without_delay) {
      std::snprintf(line, sizeof line, "  %.3f, ", x.omega_cr_rad_s);
      out << line;
      if (x.critical_mode > 0) std::snprintf(line, sizeof line, "mode %d (%.2f Hz)", x.critical_mode, x.critical_mode_hz);
      else std::snprintf(line, sizeof line, "a delay pole");
      out << line;
    }
    out << "\n";
  }
  return out.str();
}

OutputFiles partitions_outputs(const FrameModel& model, const std::vector<PartitionResult>& rows) {
  OutputFiles files;
  std::ostringstream csv;
  csv.precision(10);
  csv << "rank,kind,physical_stories,physical_floors,method,tau_cr_s,omega_cr_rad_s,critical_mode,critical_mode_hz,unstable_without_delay,error\n";
  // The chart's data: one row per analysed partition, its label and tau_cr [ms] per method ('?' none).
  std::ostringstream dat;
  dat.precision(8);
  std::vector<std::string> methods;
  std::size_t analysed = 0;
  for (const PartitionResult& r : rows) {
    const std::string stories = story_list(r.partition.physical_stories), floors = story_list(r.partition.physical_floors);
    const std::string rank = r.error.empty() ? std::to_string(r.rank) : "";
    if (!r.error.empty()) {
      csv << ',' << r.partition.kind << ',' << '"' << stories << '"' << ',' << '"' << floors << '"' << ",,,,,,," << '"' << r.error << '"' << "\n";
      continue;
    }
    if (methods.empty())
      for (const CriticalDelayResult& x : r.results) methods.push_back(x.method.method_name());
    ++analysed;
    dat << '"' << label(r.partition) << '"';
    for (const CriticalDelayResult& x : r.results) {
      csv << rank << ',' << r.partition.kind << ",\"" << stories << "\",\"" << floors << "\"," << x.method.method_name() << ',';
      if (x.found) csv << x.tau_cr_s << ',' << x.omega_cr_rad_s;
      else csv << ',';
      csv << ',';
      if (x.critical_mode > 0) csv << x.critical_mode << ',' << x.critical_mode_hz;
      else csv << ',';
      csv << ',' << (x.unstable_without_delay ? "true" : "false") << ",\n";
      if (x.unstable_without_delay) dat << " 0";
      else if (x.found) dat << ' ' << x.tau_cr_s * 1e3;
      else dat << " ?";
    }
    dat << "\n";
  }
  files.emplace_back("partitions.csv", csv.str());
  files.emplace_back("partitions.json", partitions_document(model, rows).dump(2) + "\n");
  if (analysed == 0) return files;
  files.emplace_back("partitions_chart.dat", dat.str());
  std::string body = "set datafile missing '?'\nset style data histograms\nset style histogram clustered gap 1\n"
                     "set style fill solid 0.85 border -1\nset boxwidth 0.9\nset grid ytics\n"
                     "set ylabel 'critical delay tau_cr [ms]'\nset xlabel 'partition: the physical stories, from 1 at the ground'\n"
                     "set xtics rotate by -55 scale 0 font ',9'\nset yrange [0:*]\nset key outside top center horizontal\n"
                     "set title " +
                     gp_quote(model.name + ": the delay each cut tolerates (" + std::to_string(analysed) + " partitions)") + "\nplot ";
  for (std::size_t m = 0; m < methods.size(); ++m)
    body += (m ? ", '' using " : "'partitions_chart.dat' using ") + std::to_string(m + 2) + (m ? "" : ":xtic(1)") + " title " + gp_quote(methods[m]);
  const int width = static_cast<int>(std::clamp<std::size_t>(240 + 9 * analysed * methods.size(), 900, 4000));
  files.emplace_back("partitions.gp", gp_png_and_svg("partitions", width, 650, 11, body + "\n"));
  return files;
}

std::vector<std::string> partitions_plot_scripts() { return {"partitions.gp"}; }

}  // namespace rths::analysis
