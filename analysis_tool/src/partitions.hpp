#pragma once
// Where to cut the frame: every runnable partition of a model's stories, each analysed by the
// methods of critical-delay, ranked by the delay it tolerates (rths-analyze partition).
//
// A partition is a set of physical stories (their columns the specimen's) and of physical floors
// (their masses the specimen's); every other story and floor is numerical. Which ones a rig can
// run is model::check_partition, the one rule (firmware/include/rths/model/partition.hpp): the
// enumeration proposes, the rule decides.

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "critical_delay.hpp"
#include "model_file.hpp"
#include "output_dir.hpp"

namespace rths::analysis {

// The most partitions one run analyses (rths-analyze partition refuses a --max-physical that gives more).
inline constexpr std::size_t kMaxPartitions = 20000;

struct Partition {
  std::vector<std::size_t> physical_stories;  // 1-based, ascending
  std::vector<std::size_t> physical_floors;   // 1-based, ascending (floor j is carried by story j)
  std::string kind;                           // "top block", "tested column", "tested columns" or "physical stories"
};

// The partitions of a frame of `stories` stories that the rule admits:
//   max_physical = 0: the contiguous top blocks (stories k..n physical with their floors, k >= 2)
//     and the single tested columns (one physical story, every floor numerical);
//   max_physical = K >= 1: every partition with 1..K physical stories, each with every admissible
//     choice of physical floors (a floor can be physical only under and over physical stories).
// In that order; without repeats. Cost: O(C(n, K) 2^K n) candidates checked, each O(n).
std::vector<Partition> runnable_partitions(std::size_t stories, std::size_t max_physical);

// The model's stories with the partition's roles (every other parameter as in the model).
std::vector<model::Story> with_partition(const std::vector<model::Story>& stories, const Partition& p);

struct PartitionResult {
  Partition partition;
  std::vector<CriticalDelayResult> results;  // one per method, in the methods' order
  std::string error;                         // the analysis refused the partition (the reason); results empty
  double ranking_tau_s = 0.0;                // the smallest tau_cr of the methods (1 s when stable to the search's limit)
  int rank = 0;                              // 1 = the largest ranking_tau_s; 0 for an error
};

// Every partition analysed by every method, then ranked. `progress` as CriticalDelayOptions's.
std::vector<PartitionResult> analyse_partitions(const FrameModel& model, const std::vector<Partition>& partitions,
                                                const std::vector<DelayModel>& methods, const CriticalDelayOptions& opt = {});

// {"partitions": [{"physical_stories", "physical_floors", "floors": {"numerical", "physical"}, "kind",
// "results": [result_to_json ...], "rank"}]} with the tool's provenance.
nlohmann::json partitions_document(const FrameModel& model, const std::vector<PartitionResult>& rows);

// One line per partition: rank, kind, stories, tau_cr and omega_cr per method.
std::string partitions_table(const FrameModel& model, const std::vector<PartitionResult>& rows);

// partitions.csv (one row per partition and method), partitions.json, and the chart
// partitions.gp (tau_cr per partition, one bar per method; rendered by the caller).
OutputFiles partitions_outputs(const FrameModel& model, const std::vector<PartitionResult>& rows);
std::vector<std::string> partitions_plot_scripts();

}  // namespace rths::analysis
