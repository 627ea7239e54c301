// The model TOML reader (analysis_tool/src/model_file.hpp) on arbitrary text. A bad file may only
// ever raise ModelFileError, whose message names the source; a model it accepts must hold what the
// reader promises (docs/cli.md: every number finite and > 0, a physical and a numerical story),
// and must go through the model hash and the JSON form.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_check.hpp"
#include "model_file.hpp"
#include "rths/model/model_hash.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  rths::analysis::FrameModel model;
  try {
    model = rths::analysis::parse_model(text, "fuzz.toml");
  } catch (const rths::analysis::ModelFileError& e) {
    RTHS_FUZZ_CHECK(std::string_view(e.what()).substr(0, 9) == "fuzz.toml");
    return 0;
  }
  RTHS_FUZZ_CHECK(!model.stories.empty());
  RTHS_FUZZ_CHECK(std::isfinite(model.integration.dt_s) && model.integration.dt_s > 0.0);
  RTHS_FUZZ_CHECK(std::isfinite(model.integration.lambda) && model.integration.lambda > 0.0);
  bool numerical = false, physical = false;
  for (const rths::model::Story& s : model.stories) {
    RTHS_FUZZ_CHECK(std::isfinite(s.mass_kg) && s.mass_kg > 0.0);
    RTHS_FUZZ_CHECK(std::isfinite(s.stiffness_N_per_m) && s.stiffness_N_per_m > 0.0);
    RTHS_FUZZ_CHECK(std::isfinite(s.damping_Ns_per_m) && s.damping_Ns_per_m > 0.0);
    (s.force_from == rths::model::Substructure::numerical ? numerical : physical) = true;
  }
  RTHS_FUZZ_CHECK(numerical && physical);
  (void)rths::model::model_hash(model.stories.data(), model.stories.size());
  RTHS_FUZZ_CHECK(!rths::analysis::model_to_json(model).dump().empty());
  return 0;
}
