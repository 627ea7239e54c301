// The limit-artifact loader (analysis_tool/src/limit_file.hpp) on arbitrary text. A bad file may
// only ever raise LimitFileError naming the file. An artifact it accepts must survive the trip back
// to JSON bit for bit, and the firmware's arming check must give a defined answer for it (it
// reads the artifact exactly as the controller will). The same artifact with a duplicated key is
// refused.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"
#include "limit_file.hpp"
#include "rths/limit/limit_artifact.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  rths::limit::LimitArtifact a{};
  try {
    a = rths::analysis::parse_limit_text(text, "limit file 'fuzz.json'");
  } catch (const rths::analysis::LimitFileError& e) {
    RTHS_FUZZ_CHECK(std::string_view(e.what()).find("fuzz.json") != std::string_view::npos);
    return 0;
  }
  // Every value the loader accepts is finite (JSON has no NaN), so it goes back to JSON.
  const nlohmann::json again = rths::analysis::limit_to_json(a, nlohmann::json::object());
  const rths::limit::LimitArtifact b = rths::analysis::limit_from_json(again);
  // The same artifact with a key given twice (a fake margin before the real one) is refused.
  const std::string twice = "{\"margin_s\": 0.0, " + again.dump().substr(1);
  try {
    (void)rths::analysis::parse_limit_text(twice, "limit file 'fuzz.json'");
    RTHS_FUZZ_CHECK(false);
  } catch (const rths::analysis::LimitFileError& e) {
    RTHS_FUZZ_CHECK(std::string_view(e.what()).find("'margin_s' appears twice") != std::string_view::npos);
  }
  RTHS_FUZZ_CHECK(std::memcmp(&a.integrity_sha256, &b.integrity_sha256, sizeof a.integrity_sha256) == 0);
  RTHS_FUZZ_CHECK(std::memcmp(&a.model_sha256, &b.model_sha256, sizeof a.model_sha256) == 0);
  RTHS_FUZZ_CHECK(std::memcmp(&a.tau_cr_s, &b.tau_cr_s, sizeof(double)) == 0);
  RTHS_FUZZ_CHECK(std::memcmp(&a.margin_s, &b.margin_s, sizeof(double)) == 0);
  RTHS_FUZZ_CHECK(std::memcmp(&a.dt_s, &b.dt_s, sizeof(double)) == 0);
  RTHS_FUZZ_CHECK(a.rates() == b.rates());
  RTHS_FUZZ_CHECK(rths::limit::compute_integrity(a) == rths::limit::compute_integrity(b));

  const rths::limit::ArmCheck check = rths::limit::check_for_arming(a, a.model_sha256, a.dt_s, a.lambda, a.setup());
  RTHS_FUZZ_CHECK(rths::limit::describe(check) != nullptr);
  // Arming may succeed only for an artifact whose digest is right and whose values make sense.
  if (check == rths::limit::ArmCheck::ok) {
    RTHS_FUZZ_CHECK(rths::limit::compute_integrity(a) == a.integrity_sha256);
    RTHS_FUZZ_CHECK(a.tau_cr_s > 0.0 && a.margin_s >= 0.0 && a.margin_s < a.tau_cr_s && a.dt_s > 0.0);
    RTHS_FUZZ_CHECK(a.substeps >= 1 && a.target_latency_ticks < a.substeps);
    RTHS_FUZZ_CHECK(rths::limit::interval_holding(a, a.nominal_delay_s) >= 0);
  }
  return 0;
}
