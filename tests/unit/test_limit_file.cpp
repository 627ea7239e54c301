// The limit artifact's JSON and C++ header forms (analysis_tool/src/limit_file.*): keys, exact
// round trips of every double, the errors that name the key or path, atomic writes, and a generated
// header that compiles to the same artifact.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "limit_artifact_samples.hpp"
#include "limit_file.hpp"
#include "output_dir.hpp"
#include "test_files.hpp"
#include "paths.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths::test;
namespace fs = std::filesystem;

namespace {

const char* const kRequiredKeys[] = {
    "format_version", "tool_version",   "method", "pade_order", "critical_mode",
    "story_count",    "tau_cr_s",       "omega_cr_rad_s", "margin_s", "dt_s",
    "lambda",         "substeps",       "command_order",  "target_latency_ticks",
    "compensation",   "actuator",       "nominal_delay_s", "stable_delay_intervals_s",
    "model_sha256",   "integrity_sha256"};

nlohmann::json sample_provenance() {
  return {{"model_file", "examples/three_story.toml"},
          {"results", {{"discrete-pade-2", 0.0123}, {"discrete-exact", 0.0125}}}};
}

// Runs f, which must throw LimitFileError; returns its message ("" if it did not throw).
template <typename F>
std::string limit_error(F f) {
  try {
    f();
  } catch (const rths::analysis::LimitFileError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string hex_float(double d) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", d);
  return buf;
}

}  // namespace

TEST_GROUP(LimitFile){};

TEST(LimitFile, JsonHasTheDocumentedKeys) {
  const LimitArtifact a = valid_artifact();
  const nlohmann::json j = rths::analysis::limit_to_json(a, sample_provenance());
  for (const char* key : kRequiredKeys) CHECK_TRUE(j.contains(key));
  STRCMP_EQUAL("discrete-pade", j.at("method").get<std::string>().c_str());
  LONGS_EQUAL(2, j.at("pade_order").get<int>());
  STRCMP_EQUAL("0.1.0", j.at("tool_version").get<std::string>().c_str());
  CHECK_EQUAL(a.trip_threshold_s(), j.at("trip_threshold_s").get<double>());
  STRCMP_EQUAL(hex_of(a.model_sha256).c_str(), j.at("model_sha256").get<std::string>().c_str());
  CHECK_TRUE(j.at("provenance") == sample_provenance());
  CHECK_TRUE(contains(j.at("note").get<std::string>(), "provenance"));
}

TEST(LimitFile, ExactMethodHasNullPadeOrder) {
  LimitArtifact a = unsealed_artifact();
  a.method = Method::discrete_exact;
  a.pade_order = 0;
  rths::limit::seal(a);
  const nlohmann::json j = rths::analysis::limit_to_json(a, nlohmann::json::object());
  STRCMP_EQUAL("discrete-exact", j.at("method").get<std::string>().c_str());
  CHECK_TRUE(j.at("pade_order").is_null());
  const LimitArtifact back = rths::analysis::limit_from_json(j);
  CHECK_TRUE(same_bits(a, back));
  CHECK_TRUE(arm(back) == ArmCheck::ok);
}

TEST(LimitFile, JsonTextRoundTripPreservesBitsAndIntegrity) {
  const LimitArtifact a = valid_artifact();
  const std::string text = rths::analysis::limit_to_json(a, sample_provenance()).dump(2);
  const LimitArtifact back = rths::analysis::limit_from_json(nlohmann::json::parse(text));
  CHECK_TRUE(same_bits(a, back));
  CHECK_TRUE(arm(back) == ArmCheck::ok);
}

TEST(LimitFile, JsonRoundTripOfAwkwardDoubles) {
  // Values whose shortest decimal form is long, tiny, huge, negative zero, subnormal.
  const double awkward[] = {0.1,
                            1.0 / 3.0,
                            std::nextafter(0.0123, 1.0),
                            -0.0,
                            5e-324,
                            std::numeric_limits<double>::min(),
                            std::numeric_limits<double>::max(),
                            -123456.789e200,
                            with_bit_flipped(37.5, 0)};
  for (double d : awkward) {
    LimitArtifact a = unsealed_artifact();
    a.omega_cr_rad_s = d;
    rths::limit::seal(a);
    const std::string text = rths::analysis::limit_to_json(a, nullptr).dump();
    CHECK_TRUE(same_bits(a, rths::analysis::limit_from_json(nlohmann::json::parse(text))));
  }
  // And a sweep of pseudo-random finite bit patterns (fixed seed, xorshift).
  std::uint64_t state = 0x9e3779b97f4a7c15u;
  for (int i = 0; i < 500; ++i) {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    const double d = std::bit_cast<double>(state);
    if (!std::isfinite(d)) continue;
    LimitArtifact a = unsealed_artifact();
    a.omega_cr_rad_s = d;
    const std::string text = rths::analysis::limit_to_json(a, nullptr).dump();
    CHECK_TRUE(same_bits(a, rths::analysis::limit_from_json(nlohmann::json::parse(text))));
  }
}

TEST(LimitFile, NonFiniteDoublesAreRefusedOnOutput) {
  LimitArtifact a = valid_artifact();
  a.tau_cr_s = std::numeric_limits<double>::infinity();
  CHECK_THROWS(std::invalid_argument, rths::analysis::limit_to_json(a, nullptr));
  CHECK_THROWS(std::invalid_argument, rths::analysis::limit_to_header(a, "m.toml"));
}

TEST(LimitFile, MissingKeyErrorNamesTheKey) {
  const nlohmann::json good = rths::analysis::limit_to_json(valid_artifact(), nullptr);
  for (const char* key : kRequiredKeys) {
    nlohmann::json j = good;
    j.erase(key);
    const std::string message = limit_error([&] { rths::analysis::limit_from_json(j); });
    CHECK_TRUE(contains(message, std::string("'") + key + "'"));
    CHECK_TRUE(contains(message, "missing"));
  }
  // Derived and informational keys are optional.
  nlohmann::json j = good;
  j.erase("trip_threshold_s");
  j.erase("provenance");
  j.erase("note");
  CHECK_TRUE(arm(rths::analysis::limit_from_json(j)) == ArmCheck::ok);
}

TEST(LimitFile, MistypedKeyErrorNamesTheKey) {
  const nlohmann::json good = rths::analysis::limit_to_json(valid_artifact(), nullptr);
  struct Case {
    const char* key;
    nlohmann::json value;
  };
  const Case cases[] = {
      {"format_version", "1"},
      {"format_version", 1.0},
      {"format_version", -1},
      {"format_version", 4294967296ull},
      {"tool_version", 1},
      {"tool_version", "0123456789abcdef"},  // 16 characters leave no room for the NUL
      {"method", "pade"},
      {"method", 1},
      {"pade_order", "2"},
      {"pade_order", 256},
      {"pade_order", -1},
      {"critical_mode", 65536},
      {"critical_mode", true},
      {"story_count", nullptr},
      {"tau_cr_s", "0.0123"},
      {"tau_cr_s", nullptr},
      {"omega_cr_rad_s", nlohmann::json::array()},
      {"margin_s", false},
      {"dt_s", nlohmann::json::object()},
      {"lambda", "4"},
      {"model_sha256", std::string(63, 'a')},
      {"model_sha256", std::string(63, 'a') + "g"},
      {"integrity_sha256", 0},
  };
  for (const Case& c : cases) {
    nlohmann::json j = good;
    j[c.key] = c.value;
    const std::string message = limit_error([&] { rths::analysis::limit_from_json(j); });
    CHECK_TRUE(contains(message, std::string("'") + c.key + "'"));
  }
  CHECK_TRUE(contains(limit_error([] { rths::analysis::limit_from_json(nlohmann::json::array()); }),
                      "object"));
}

TEST(LimitFile, IntegerValuedDoublesMayBeWrittenAsIntegers) {
  nlohmann::json j = rths::analysis::limit_to_json(valid_artifact(), nullptr);
  j["lambda"] = 4;  // how a person would type it
  CHECK_TRUE(arm(rths::analysis::limit_from_json(j)) == ArmCheck::ok);
}

TEST(LimitFile, ReaderDoesNotVerifyIntegrity) {
  nlohmann::json j = rths::analysis::limit_to_json(valid_artifact(), nullptr);
  j["tau_cr_s"] = 1.0;
  j["trip_threshold_s"] = 1.0 - j["margin_s"].get<double>();  // edited consistently
  const LimitArtifact edited = rths::analysis::limit_from_json(j);
  CHECK_TRUE(arm(edited) == ArmCheck::integrity_mismatch);
}

// Issue 16: the parser kept the last of two equal keys; a person reads the first.
TEST(LimitFile, ADuplicateKeyIsRefusedNamingIt) {
  const std::string good = rths::analysis::limit_to_json(valid_artifact(), {{"model_file", "m.toml"}}).dump(2);
  CHECK_TRUE(same_bits(valid_artifact(), rths::analysis::parse_limit_text(good, "limit file 'ok.json'")));
  // A fake margin put before the real one, at the top level and inside provenance.
  const std::string top = "{\n  \"margin_s\": 0.0," + good.substr(1);
  std::string message = limit_error([&] { rths::analysis::parse_limit_text(top, "limit file 'dup.json'"); });
  CHECK_TEXT(contains(message, "limit file 'dup.json': key 'margin_s' appears twice"), message.c_str());
  std::string nested = good;
  nested.replace(nested.find("\"model_file\""), 0, "\"model_file\": \"other.toml\", ");
  message = limit_error([&] { rths::analysis::parse_limit_text(nested, "limit file 'dup.json'"); });
  CHECK_TEXT(contains(message, "key 'model_file' appears twice"), message.c_str());
  // The same name in two different objects is no duplicate.
  const std::string apart = rths::analysis::limit_to_json(valid_artifact(), {{"margin_s", "as given"}}).dump();
  CHECK_TRUE(same_bits(valid_artifact(), rths::analysis::parse_limit_text(apart, "limit file 'ok.json'")));
}

TEST(LimitFile, AnUnknownKeyIsRefusedNamingIt) {
  nlohmann::json j = rths::analysis::limit_to_json(valid_artifact(), nullptr);
  j["trip_threshold_ms"] = 11.3;
  const std::string message = limit_error([&] { rths::analysis::limit_from_json(j); });
  CHECK_TEXT(contains(message, "unknown key 'trip_threshold_ms'"), message.c_str());
}

TEST(LimitFile, ATripThresholdThatDisagreesIsRefusedNamingBothValues) {
  const LimitArtifact a = valid_artifact();
  nlohmann::json j = rths::analysis::limit_to_json(a, nullptr);
  CHECK_TRUE(arm(rths::analysis::limit_from_json(j)) == ArmCheck::ok);  // as written: exact
  j["trip_threshold_s"] = a.trip_threshold_s() + 1e-4;  // edited by hand: the digest does not cover it
  const std::string message = limit_error([&] { rths::analysis::limit_from_json(j); });
  char derived[64];
  std::snprintf(derived, sizeof derived, "%.17g s", a.trip_threshold_s());
  CHECK_TEXT(contains(message, "key 'trip_threshold_s' is "), message.c_str());
  CHECK_TEXT(contains(message, derived), message.c_str());
  CHECK_TEXT(contains(message, "tau_cr_s - margin_s"), message.c_str());
  j["trip_threshold_s"] = "soon";
  CHECK_TRUE(contains(limit_error([&] { rths::analysis::limit_from_json(j); }), "'trip_threshold_s' must be a number"));
}

// Issue 16: /dev/zero was read for 28 s until bad_alloc; a FIFO blocked the read for good.
TEST(LimitFile, OnlyARegularFileOfAtMost16MiBIsRead) {
  const TempDir dir;
  const std::string fifo = dir.file("limit.fifo");
  CHECK_EQUAL(0, ::mkfifo(fifo.c_str(), 0600));
  std::string message = limit_error([&] { rths::analysis::read_limit_file(fifo); });
  CHECK_TEXT(contains(message, "limit file '" + fifo + "': cannot read the file: it is a FIFO"), message.c_str());
  message = limit_error([] { rths::analysis::read_limit_file("/dev/zero"); });
  CHECK_TEXT(contains(message, "'/dev/zero': cannot read the file: it is a character device"), message.c_str());
  message = limit_error([&] { rths::analysis::read_limit_file(dir.path()); });
  CHECK_TEXT(contains(message, "it is a directory"), message.c_str());
  // Sparse: 16 MiB + 1 byte on disk costs nothing, and is refused before it is read.
  const std::string big = dir.write("big.json", "");
  fs::resize_file(big, (std::uintmax_t{16} << 20) + 1);
  message = limit_error([&] { rths::analysis::read_limit_file(big); });
  CHECK_TEXT(contains(message, "it is 16777217 bytes, over the limit of 16777216 bytes"), message.c_str());
}

TEST(LimitFile, WriteAndReadFile) {
  const TempDir dir;
  const std::string path = dir.file("limit.json");
  const LimitArtifact a = valid_artifact();
  rths::analysis::write_file_atomically(path, "old content that is longer than nothing");
  const std::string text = rths::analysis::limit_to_json(a, sample_provenance()).dump(2) + "\n";
  rths::analysis::write_file_atomically(path, text);
  CHECK_TRUE(read_file(path) == text);  // fully replaced, not overwritten in place
  const LimitArtifact back = rths::analysis::read_limit_file(path);
  CHECK_TRUE(same_bits(a, back));
  // No temporary files left behind.
  LONGS_EQUAL(1, std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()));
}

TEST(LimitFile, FileErrorsNameThePathAndKey) {
  const TempDir dir;
  const std::string missing = dir.file("no_such.json");
  CHECK_TRUE(contains(limit_error([&] { rths::analysis::read_limit_file(missing); }), missing));

  const std::string broken = dir.file("broken.json");
  rths::analysis::write_file_atomically(broken, "{\"format_version\": ");
  const std::string parse_message =
      limit_error([&] { rths::analysis::read_limit_file(broken); });
  CHECK_TRUE(contains(parse_message, broken));
  CHECK_TRUE(contains(parse_message, "JSON"));

  // A number too large for a double is bad JSON for us too, not an escaping library exception
  // (found by fuzz_limit_artifact).
  const std::string huge = dir.file("huge.json");
  rths::analysis::write_file_atomically(huge, "{\"dt_s\": 0.0347e9681}");
  const std::string huge_message = limit_error([&] { rths::analysis::read_limit_file(huge); });
  CHECK_TRUE(contains(huge_message, huge));
  CHECK_TRUE(contains(huge_message, "not valid JSON"));
  CHECK_TRUE(contains(huge_message, "number overflow"));

  nlohmann::json j = rths::analysis::limit_to_json(valid_artifact(), nullptr);
  j["dt_s"] = "fast";
  const std::string typed = dir.file("typed.json");
  rths::analysis::write_file_atomically(typed, j.dump());
  const std::string key_message = limit_error([&] { rths::analysis::read_limit_file(typed); });
  CHECK_TRUE(contains(key_message, typed));
  CHECK_TRUE(contains(key_message, "'dt_s'"));
}

TEST(LimitFile, AFileSetIsWrittenWholeOrNotAtAllAndTwoWritersNeverMix) {
  const TempDir dir;
  const std::string a = dir.file("a.json"), b = dir.file("b.hpp"), c = dir.file("c.csv");
  rths::analysis::write_file_set({{a, "old a"}, {b, "old b"}});
  // The third target is a directory: the set is refused before anything is replaced.
  fs::create_directory(c);
  try {
    rths::analysis::write_file_set({{a, "new a"}, {b, "new b"}, {c, "new c"}});
    FAIL("expected std::runtime_error");
  } catch (const std::runtime_error& e) {
    CHECK_TRUE(contains(e.what(), c));
  }
  STRCMP_EQUAL("old a", read_file(a).c_str());
  STRCMP_EQUAL("old b", read_file(b).c_str());
  LONGS_EQUAL(3, std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()));  // no temporaries, no links
  fs::remove(c);
  // Two processes writing the same pair, 50 sets each (two `limit` runs on one --out): every
  // pair read afterwards is one writer's.
  for (int trial = 0; trial < 20; ++trial) {
    pid_t writers[2];
    for (int w = 0; w < 2; ++w) {
      writers[w] = ::fork();
      if (writers[w] == 0) {
        const std::string tag = w == 0 ? "one" : "two";
        try {
          for (int i = 0; i < 50; ++i) rths::analysis::write_file_set({{a, tag + " a"}, {b, tag + " b"}});
        } catch (...) {
          ::_exit(1);
        }
        ::_exit(0);
      }
    }
    for (pid_t pid : writers) {
      int status = -1;
      ::waitpid(pid, &status, 0);
      CHECK_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    }
    const std::string ra = read_file(a), rb = read_file(b);
    STRCMP_EQUAL(ra.substr(0, 3).c_str(), rb.substr(0, 3).c_str());
  }
  LONGS_EQUAL(2, std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()));
}

TEST(LimitFile, AtomicWriteFailureNamesThePath) {
  const TempDir dir;
  const std::string path = dir.file("missing_dir/limit.json");
  try {
    rths::analysis::write_file_atomically(path, "x");
    FAIL("expected std::runtime_error");
  } catch (const std::runtime_error& e) {
    CHECK_TRUE(contains(e.what(), path));
  }
}

TEST(LimitFile, HeaderHoldsExactHexFloatsAndDigests) {
  const LimitArtifact a = valid_artifact();
  const std::string header = rths::analysis::limit_to_header(a, "examples/three_story.toml");
  CHECK_TRUE(contains(header, "#pragma once"));
  CHECK_TRUE(contains(header, "#include \"rths/limit/limit_artifact.hpp\""));
  CHECK_TRUE(contains(header, "namespace rths::generated"));
  CHECK_TRUE(contains(header, "inline constexpr rths::limit::LimitArtifact kLimitArtifact"));
  CHECK_TRUE(contains(header, "Generated by rths-analyze"));
  CHECK_TRUE(contains(header, "examples/three_story.toml"));
  CHECK_TRUE(contains(header, ".tau_cr_s = 0x1.930be0ded288dp-7,"));  // 0.0123
  CHECK_TRUE(contains(header, ".omega_cr_rad_s = 0x1.2cp+5,"));       // 37.5
  CHECK_TRUE(contains(header, ".margin_s = " + hex_float(a.margin_s) + ","));
  CHECK_TRUE(contains(header, ".dt_s = 0x1p-10,"));
  CHECK_TRUE(contains(header, ".lambda = 0x1p+2,"));
  CHECK_TRUE(contains(header, ".method = rths::limit::Method::discrete_pade,"));
  char first_bytes[32];
  std::snprintf(first_bytes, sizeof first_bytes, "{{0x%02x, 0x%02x", a.integrity_sha256[0],
                a.integrity_sha256[1]);
  CHECK_TRUE(contains(header, std::string(".integrity_sha256 = ") + first_bytes));
}

TEST(LimitFile, HeaderCommentCannotBeBrokenByTheModelName) {
  const std::string header =
      rths::analysis::limit_to_header(valid_artifact(), "evil\nint x = 1;\\");
  CHECK_FALSE(contains(header, "\nint x = 1;"));
  CHECK_TRUE(contains(header, "evil?int x = 1;\\\""));  // quoted: no line splice
}

// Writes the header of `a`, and a probe with static_asserts on every field whose expected values
// are written independently of the generator (integers in decimal, doubles as their bit
// patterns); compiles it with the firmware's flags. The compiler's exit status.
namespace {
int compile_header_probe(const LimitArtifact& a, const std::string& method_literal) {
  const TempDir dir;
  rths::analysis::write_file_atomically(dir.file("limit_generated.hpp"),
                                        rths::analysis::limit_to_header(a, "reference model"));
  std::string probe =
      "#include <bit>\n#include <cstdint>\n#include \"limit_generated.hpp\"\n"
      "constexpr const auto& k = rths::generated::kLimitArtifact;\n";
  const auto expect = [&probe](const std::string& condition) {
    probe += "static_assert(" + condition + ");\n";
  };
  const auto expect_bits = [&](const std::string& name, double value) {
    expect("std::bit_cast<std::uint64_t>(k." + name + ") == " + std::to_string(bits(value)) + "ull");
  };
  expect("k.format_version == " + std::to_string(a.format_version));
  for (std::size_t i = 0; i < a.tool_version.size(); ++i) {
    expect("k.tool_version[" + std::to_string(i) + "] == " +
           std::to_string(static_cast<int>(a.tool_version[i])));
  }
  expect("k.method == " + method_literal);
  expect("k.pade_order == " + std::to_string(a.pade_order));
  expect("k.critical_mode == " + std::to_string(a.critical_mode));
  expect("k.story_count == " + std::to_string(a.story_count));
  const std::pair<const char*, double> doubles[] = {{"tau_cr_s", a.tau_cr_s},
                                                    {"omega_cr_rad_s", a.omega_cr_rad_s},
                                                    {"margin_s", a.margin_s},
                                                    {"dt_s", a.dt_s},
                                                    {"lambda", a.lambda},
                                                    {"compensation.compensated_delay_s", a.compensation.compensated_delay_s},
                                                    {"actuator.time_constant_s", a.actuator.time_constant_s},
                                                    {"actuator.natural_frequency_hz", a.actuator.natural_frequency_hz},
                                                    {"actuator.damping_ratio", a.actuator.damping_ratio},
                                                    {"nominal_delay_s", a.nominal_delay_s}};
  for (const auto& [name, value] : doubles) expect_bits(name, value);
  expect("static_cast<int>(k.compensation.mode) == " + std::to_string(static_cast<int>(a.compensation.mode)));
  expect("k.compensation.order == " + std::to_string(a.compensation.order));
  expect("static_cast<int>(k.actuator.dynamics) == " + std::to_string(static_cast<int>(a.actuator.dynamics)));
  expect("k.interval_count == " + std::to_string(a.interval_count));
  for (std::size_t i = 0; i < a.stable_intervals.size(); ++i) {
    expect_bits("stable_intervals[" + std::to_string(i) + "].lo_s", a.stable_intervals[i].lo_s);
    expect_bits("stable_intervals[" + std::to_string(i) + "].hi_s", a.stable_intervals[i].hi_s);
  }
  expect("k.tau_cr_s == 0.0123");  // and as the decimal literal the test started from
  for (std::size_t i = 0; i < 32; ++i) {
    expect("k.model_sha256[" + std::to_string(i) + "] == " + std::to_string(a.model_sha256[i]));
    expect("k.integrity_sha256[" + std::to_string(i) + "] == " +
           std::to_string(a.integrity_sha256[i]));
  }
  const std::string probe_path = dir.file("probe.cpp");
  rths::analysis::write_file_atomically(probe_path, probe);

  // Same flags as the firmware must live with.
  const std::string command =
      "${CXX:-c++} -std=c++20 -fsyntax-only -fno-exceptions -fno-rtti -Wall -Wextra -Wpedantic "
      "-Werror -I'" + rths::test::source_path("firmware/include") + "' -I'" + rths::test::kGeneratedIncludeDir + "' -I'" +
      dir.path() + "' '" + probe_path + "'";
  return std::system(command.c_str());
}
}  // namespace

TEST(LimitFile, GeneratedHeaderCompilesAndEqualsTheOriginal) {
  const LimitArtifact a = valid_artifact();
  CHECK_TRUE(arm(a) == ArmCheck::ok);
  LONGS_EQUAL(0, compile_header_probe(a, "rths::limit::Method::discrete_pade"));
}

TEST(LimitFile, GeneratedHeaderOfARigLoopLimitCompilesAndEqualsTheOriginal) {
  const LimitArtifact a = rig_loop_artifact();
  CHECK_TRUE(rths::limit::check_for_arming(a, reference_model_hash(), kDt, kLambda, rig_loop_setup()) == ArmCheck::ok);
  LONGS_EQUAL(0, compile_header_probe(a, "rths::limit::Method::rig_loop"));
}

TEST(LimitFile, ARigLoopLimitRoundTripsThroughJsonWithItsLoopAndIntervals) {
  const LimitArtifact a = rig_loop_artifact();
  const nlohmann::json j = rths::analysis::limit_to_json(a, nullptr);
  STRCMP_EQUAL("rig-loop", j.at("method").get<std::string>().c_str());
  CHECK_TRUE(j.at("pade_order").is_null());
  CHECK_TRUE(j.at("compensation") == nlohmann::json({{"mode", "polynomial"}, {"order", 1}, {"compensated_delay_s", 0.008}}));
  STRCMP_EQUAL("first-order", j.at("actuator").at("dynamics").get<std::string>().c_str());
  CHECK_EQUAL(0.005, j.at("actuator").at("time_constant_s").get<double>());
  CHECK_EQUAL(0.008, j.at("nominal_delay_s").get<double>());
  CHECK_TRUE(j.at("stable_delay_intervals_s") == nlohmann::json::parse("[[0.0, 0.001], [0.003, 0.0123]]"));
  const LimitArtifact back = rths::analysis::limit_from_json(nlohmann::json::parse(j.dump()));
  CHECK_TRUE(same_bits(a, back));
  CHECK_TRUE(rths::limit::check_for_arming(back, reference_model_hash(), kDt, kLambda, rig_loop_setup()) == ArmCheck::ok);
}

TEST(LimitFile, TheLoopAndTheIntervalsAreReadStrictlyNamingTheKey) {
  const nlohmann::json good = rths::analysis::limit_to_json(rig_loop_artifact(), nullptr);
  struct Case {
    const char* pointer;  // JSON pointer of the value changed
    nlohmann::json value;
    const char* expected;
  };
  const Case cases[] = {
      {"/compensation", "poly:1", "key 'compensation' must be an object"},
      {"/compensation/mode", "poly", "key 'compensation.mode' must be \"none\", \"polynomial\" or \"adaptive\""},
      {"/compensation/order", 1.5, "key 'compensation.order' must be an integer"},
      {"/compensation/order", -1, "key 'compensation.order' must be between 0 and 255"},
      {"/compensation/compensated_delay_s", "8 ms", "key 'compensation.compensated_delay_s' must be a number"},
      {"/compensation/tau_c", 0.008, "unknown key 'compensation.tau_c'"},
      {"/actuator/dynamics", "second-order", "key 'actuator.dynamics' must be \"none\", \"first-order\" or \"third-order\""},
      {"/actuator/time_constant_ms", 5, "unknown key 'actuator.time_constant_ms'"},
      {"/nominal_delay_s", nullptr, "key 'nominal_delay_s' must be a number"},
      {"/stable_delay_intervals_s", nlohmann::json::array(), "key 'stable_delay_intervals_s' must be a list of 1 to 8"},
      {"/stable_delay_intervals_s", nlohmann::json::parse("[[0,1],[2,3],[4,5],[6,7],[8,9],[10,11],[12,13],[14,15],[16,17]]"),
       "must be a list of 1 to 8"},
      {"/stable_delay_intervals_s/1", nlohmann::json::parse("[0.003]"), "entry 2 must be [lo, hi], two numbers"},
      {"/stable_delay_intervals_s/0", 0.001, "entry 1 must be [lo, hi], two numbers"},
  };
  for (const Case& c : cases) {
    nlohmann::json j = good;
    j[nlohmann::json::json_pointer(c.pointer)] = c.value;
    const std::string message = limit_error([&] { rths::analysis::limit_from_json(j); });
    CHECK_TEXT(contains(message, c.expected), (std::string(c.pointer) + ": " + message).c_str());
  }
  for (const char* key : {"mode", "order", "compensated_delay_s"}) {
    nlohmann::json j = good;
    j["compensation"].erase(key);
    CHECK_TRUE(contains(limit_error([&] { rths::analysis::limit_from_json(j); }),
                        std::string("key 'compensation.") + key + "' is missing"));
  }
}

// Format 2 certified a pure delay on an uncompensated loop: read as format 3 it would arm a
// compensated controller. Refused with the way out.
TEST(LimitFile, AFormatTwoOrOneFileIsRefusedWithHowToRegenerateIt) {
  for (int version : {1, 2}) {
    nlohmann::json j = rths::analysis::limit_to_json(valid_artifact(), nullptr);
    j["format_version"] = version;
    for (const char* key : {"compensation", "actuator", "nominal_delay_s", "stable_delay_intervals_s"}) j.erase(key);
    const std::string message = limit_error([&] { rths::analysis::parse_limit_text(j.dump(), "limit file 'old.json'"); });
    CHECK_TEXT(contains(message, "limit file 'old.json': format_version " + std::to_string(version) + " (written by rths 0.1.0 and earlier) is no longer read"),
               message.c_str());
    CHECK_TEXT(contains(message, "Regenerate the file from its model with rths-analyze limit"), message.c_str());
  }
  {
    // Format 3 (0.2.0) had no thresholds per actuator.
    nlohmann::json j = rths::analysis::limit_to_json(valid_artifact(), nullptr);
    j["format_version"] = 3;
    j.erase("actuator_tau_s");
    const std::string message = limit_error([&] { rths::analysis::parse_limit_text(j.dump(), "limit file 'v3.json'"); });
    CHECK_TEXT(contains(message, "limit file 'v3.json': format_version 3 (written by rths 0.2.0) is no longer read"), message.c_str());
    CHECK_TEXT(contains(message, "Regenerate the file from its model with rths-analyze limit"), message.c_str());
  }
  nlohmann::json j = rths::analysis::limit_to_json(valid_artifact(), nullptr);
  j["format_version"] = 5;
  const std::string message = limit_error([&] { rths::analysis::limit_from_json(j); });
  CHECK_TEXT(contains(message, "key 'format_version' is 5: this tool reads format 4"), message.c_str());
}

// A threshold per actuator: written, read back and sealed as it was; a bad list refused by name.
TEST(LimitFile, PerActuatorThresholdsRoundTrip) {
  LimitArtifact a = valid_artifact();
  a.method = rths::limit::Method::discrete_exact;
  a.pade_order = 0;
  a.actuator_count = 2;
  a.actuator_tau_s[0] = a.tau_cr_s;
  a.actuator_tau_s[1] = 2.5 * a.tau_cr_s;
  rths::limit::seal(a);
  const nlohmann::json j = rths::analysis::limit_to_json(a, nullptr);
  CHECK_EQUAL(2u, j["actuator_tau_s"].size());
  const LimitArtifact b = rths::analysis::limit_from_json(j);
  CHECK_EQUAL(2, b.actuator_count);
  CHECK_TRUE(bits(b.actuator_tau_s[1]) == bits(a.actuator_tau_s[1]));
  CHECK_TRUE(b.integrity_sha256 == a.integrity_sha256 && rths::limit::compute_integrity(b) == b.integrity_sha256);
  CHECK_EQUAL(0u, rths::analysis::limit_to_json(valid_artifact(), nullptr)["actuator_tau_s"].size());
  for (const char* bad : {R"("0.004")", R"([0.004, "x"])", R"([1, 2, 3, 4, 5])"}) {
    nlohmann::json k = j;
    k["actuator_tau_s"] = nlohmann::json::parse(bad);
    const std::string message = limit_error([&] { rths::analysis::limit_from_json(k); });
    CHECK_TEXT(contains(message, "actuator_tau_s"), message.c_str());
  }
}
