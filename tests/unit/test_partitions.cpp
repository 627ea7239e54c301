// rths-analyze partition (partitions.hpp): the enumeration against the partition rule, the table
// against direct critical-delay runs of model files with those roles, the ranking, and the
// command's refusals.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command_runner.hpp"
#include "critical_delay.hpp"
#include "frame_matrices.hpp"
#include "methods.hpp"
#include "model_file.hpp"
#include "partitions.hpp"
#include "paths.hpp"
#include "rths/model/partition.hpp"
#include "test_files.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths::analysis;

namespace {

// A 5-storey frame, not uniform (so that no two cuts tie), the roles written in TOML as a user
// would: `substructure` per story, `floor = "numerical"` under a tested column.
std::string five_storey(const std::vector<std::size_t>& physical_stories, const std::vector<std::size_t>& physical_floors) {
  const double mass[] = {1200, 1100, 1000, 900, 800}, k[] = {3.0e6, 2.6e6, 2.2e6, 1.8e6, 1.4e6};
  std::string t = "[model]\nname = \"five storeys\"\n[integration]\nlambda = 4.0\ndt_s = 0.00048828125\n";
  for (std::size_t i = 1; i <= 5; ++i) {
    const bool phys = std::count(physical_stories.begin(), physical_stories.end(), i) > 0;
    const bool floor_phys = std::count(physical_floors.begin(), physical_floors.end(), i) > 0;
    t += "[[story]]\nmass_kg = " + std::to_string(mass[i - 1]) + "\nstiffness_N_per_m = " + std::to_string(k[i - 1]) +
         "\ndamping_ratio = 0.03\nsubstructure = \"" + (phys ? "physical" : "numerical") + "\"\n";
    if (phys && !floor_phys) t += "floor = \"numerical\"\n";
  }
  return t;
}

bool same_result(const CriticalDelayResult& a, const CriticalDelayResult& b) {
  return a.found == b.found && a.tau_cr_s == b.tau_cr_s && a.omega_cr_rad_s == b.omega_cr_rad_s && a.critical_mode == b.critical_mode;
}

}  // namespace

TEST_GROUP(Partitions) {
  rths::test::TempDir dir{"rths_partitions"};
};

TEST(Partitions, TheDefaultListIsTheTopBlocksAndTheTestedColumns) {
  const std::vector<Partition> p = runnable_partitions(5, 0);
  LONGS_EQUAL(9, p.size());
  for (std::size_t k = 0; k < 4; ++k) {  // top blocks 2-5, 3-5, 4-5, 5
    STRCMP_EQUAL("top block", p[k].kind.c_str());
    LONGS_EQUAL(k + 2, p[k].physical_stories.front());
    CHECK(p[k].physical_floors == p[k].physical_stories);
  }
  for (std::size_t i = 1; i <= 5; ++i) {
    STRCMP_EQUAL("tested column", p[3 + i].kind.c_str());
    CHECK(p[3 + i].physical_stories == std::vector<std::size_t>{i});
    CHECK(p[3 + i].physical_floors.empty());
  }
  CHECK(runnable_partitions(1, 0).empty() == false);  // a single story: its column tested on a numerical floor
  LONGS_EQUAL(1, runnable_partitions(1, 0).size());
}

// Every candidate the rule admits, no other, none twice: each listed partition passes
// check_partition, and brute force over every role assignment of a 4-storey frame with at most
// 2 physical stories finds the same set.
TEST(Partitions, WithMorePhysicalStoriesEveryRunnablePartitionOnce) {
  const std::size_t n = 4;
  const std::vector<Partition> p = runnable_partitions(n, 2);
  std::set<std::pair<std::vector<std::size_t>, std::vector<std::size_t>>> listed;
  for (const Partition& x : p) {
    CHECK(listed.insert({x.physical_stories, x.physical_floors}).second);
    const std::vector<rths::model::Story> s = with_partition(std::vector<rths::model::Story>(n), x);
    CHECK(rths::model::check_partition(s.data(), s.size()).ok());
  }
  std::set<std::pair<std::vector<std::size_t>, std::vector<std::size_t>>> brute;
  for (unsigned stories = 1; stories < (1U << n); ++stories) {
    if (__builtin_popcount(stories) > 2) continue;
    for (unsigned floors = 0; floors < (1U << n); ++floors) {
      std::vector<rths::model::Story> s(n);
      std::vector<std::size_t> ps, pf;
      for (std::size_t i = 0; i < n; ++i) {
        if ((stories >> i) & 1U) s[i].force_from = rths::model::Substructure::physical, ps.push_back(i + 1);
        if ((floors >> i) & 1U) s[i].mass_from = rths::model::Substructure::physical, pf.push_back(i + 1);
      }
      if (rths::model::check_partition(s.data(), s.size()).ok()) brute.insert({ps, pf});
    }
  }
  CHECK(listed == brute);
  LONGS_EQUAL(brute.size(), p.size());
}

// Two entries of the table, a top block and a tested column, equal critical-delay on model files
// with those roles, bit for bit; the ranks are 1..N by the smallest tau_cr of the methods.
TEST(Partitions, EntriesEqualDirectRunsAndTheRankOrdersTheDelay) {
  const FrameModel m = load_model_file(dir.write("five.toml", five_storey({5}, {5})));
  const auto methods = select_methods(std::nullopt, 1, m.integration.dt_s);
  const std::vector<PartitionResult> rows = analyse_partitions(m, runnable_partitions(5, 0), methods);
  LONGS_EQUAL(9, rows.size());
  const auto find = [&](const std::vector<std::size_t>& stories, bool floors) -> const PartitionResult& {
    for (const PartitionResult& r : rows)
      if (r.partition.physical_stories == stories && r.partition.physical_floors.empty() != floors) return r;
    FAIL("partition not listed");
    return rows.front();
  };
  const PartitionResult& top = find({3, 4, 5}, true);
  const PartitionResult& column = find({2}, false);
  const auto direct_top = run_methods(load_model_file(dir.write("top.toml", five_storey({3, 4, 5}, {3, 4, 5}))), methods);
  const auto direct_column = run_methods(load_model_file(dir.write("column.toml", five_storey({2}, {}))), methods);
  LONGS_EQUAL(4, top.results.size());
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK(top.results[i].found);
    CHECK(same_result(top.results[i], direct_top[i]));
    CHECK(same_result(column.results[i], direct_column[i]));
  }
  std::vector<int> ranks;
  for (const PartitionResult& r : rows) ranks.push_back(r.rank);
  std::sort(ranks.begin(), ranks.end());
  for (int i = 0; i < 9; ++i) LONGS_EQUAL(i + 1, ranks[static_cast<std::size_t>(i)]);
  for (const PartitionResult& a : rows)
    for (const PartitionResult& b : rows)
      if (a.rank < b.rank) CHECK(a.ranking_tau_s >= b.ranking_tau_s);
  const auto smallest = std::min_element(top.results.begin(), top.results.end(),
                                         [](const auto& a, const auto& b) { return a.tau_cr_s < b.tau_cr_s; });
  DOUBLES_EQUAL(smallest->tau_cr_s, top.ranking_tau_s, 0.0);
}

TEST(Partitions, TheCommandWritesTheTableJsonCsvAndChartAndRefusesBadOptions) {
  const std::string model = dir.write("five.toml", five_storey({5}, {5}));
  const std::string out = dir.file("out");
  const rths::test::CommandResult r =
      rths::test::run_command(rths::test::kAnalyzeExe, "partition '" + model + "' --json --method discrete-exact --out '" + out + "'");
  LONGS_EQUAL_TEXT(0, r.code, rths::test::describe(r).c_str());
  const nlohmann::json j = nlohmann::json::parse(r.out);
  LONGS_EQUAL(9, j["partitions"].size());
  const nlohmann::json& first = j["partitions"][0];
  CHECK(first["physical_stories"] == nlohmann::json::array({2, 3, 4, 5}));
  CHECK(first["floors"]["numerical"] == nlohmann::json::array({1}));
  CHECK(first["results"][0]["method"] == "discrete-exact");
  CHECK(first["rank"].is_number_integer());
  for (const char* f : {"partitions.csv", "partitions.json", "partitions.gp", "partitions_chart.dat"})
    CHECK_TEXT(std::filesystem::exists(out + "/" + f), f);
  std::ifstream csv(out + "/partitions.csv");
  std::string header;
  std::getline(csv, header);
  STRCMP_CONTAINS("rank,kind,physical_stories,physical_floors,method,tau_cr_s", header.c_str());
  for (const std::string bad : {"--max-physical -1", "--max-physical 6", "--method nonsense", "--pade-order 9"}) {
    const rths::test::CommandResult b = rths::test::run_command(rths::test::kAnalyzeExe, "partition '" + model + "' " + bad);
    LONGS_EQUAL_TEXT(2, b.code, (bad + "\n" + rths::test::describe(b)).c_str());
  }
  const rths::test::CommandResult big = rths::test::run_command(rths::test::kAnalyzeExe, "partition '" + model + "' --max-physical 6");
  STRCMP_CONTAINS("--max-physical must be 0..5", big.err.c_str());
}
