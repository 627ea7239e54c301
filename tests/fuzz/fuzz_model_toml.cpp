// The model TOML reader (analysis_tool/src/model_file.hpp) on arbitrary text. A bad file may only
// ever raise ModelFileError, whose message names the source; a model it accepts must hold what the
// reader promises (docs/cli.md: every number in its range, a physical and a numerical story),
// and must go through the model hash and the JSON form.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_check.hpp"
#include "model_file.hpp"
#include "value_range.hpp"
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
  using namespace rths::analysis;
  RTHS_FUZZ_CHECK(in_range(model.integration.dt_s, kTimeStepRange));
  RTHS_FUZZ_CHECK(in_range(model.integration.lambda, kLambdaRange));
  bool numerical = false, physical = false;
  for (const rths::model::Story& s : model.stories) {
    // Every value in its documented range (value_range.hpp); the damping ratio read back from
    // c = 2 zeta sqrt(k m) to within rounding.
    RTHS_FUZZ_CHECK(in_range(s.mass_kg, kMassRange));
    RTHS_FUZZ_CHECK(in_range(s.stiffness_N_per_m, kStiffnessRange));
    RTHS_FUZZ_CHECK(std::isfinite(s.damping_Ns_per_m) && s.damping_Ns_per_m > 0.0);
    const double zeta = s.damping_Ns_per_m / (2.0 * std::sqrt(s.stiffness_N_per_m) * std::sqrt(s.mass_kg));
    RTHS_FUZZ_CHECK(zeta >= kDampingRatioRange.lo * (1 - 1e-12) && zeta <= kDampingRatioRange.hi * (1 + 1e-12));
    (s.force_from == rths::model::Substructure::numerical ? numerical : physical) = true;
  }
  RTHS_FUZZ_CHECK(numerical && physical);
  (void)rths::model::model_hash(model.stories.data(), model.stories.size());
  RTHS_FUZZ_CHECK(!rths::analysis::model_to_json(model).dump().empty());
  return 0;
}
