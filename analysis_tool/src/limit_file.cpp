#include "limit_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <set>
#include <span>
#include <sstream>
#include <string_view>
#include <vector>
#include <utility>

#include "input_file.hpp"
#include "rths/crypto/sha256.hpp"
#include "rths/version.hpp"

namespace rths::analysis {
namespace {

using nlohmann::json;

constexpr limit::Method kMethods[] = {limit::Method::discrete_pade, limit::Method::discrete_exact,
                                      limit::Method::multi_rate_lifted, limit::Method::rig_loop};
constexpr model::CompensationMode kCompensationModes[] = {model::CompensationMode::none, model::CompensationMode::polynomial,
                                                          model::CompensationMode::adaptive};
constexpr model::ActuatorDynamics kDynamics[] = {model::ActuatorDynamics::none, model::ActuatorDynamics::first_order,
                                                 model::ActuatorDynamics::third_order};

// "\"a\", \"b\" or \"c\"" from names.
template <typename Enum, std::size_t N, typename Name>
std::string one_of(const Enum (&values)[N], Name name) {
  std::string out;
  for (std::size_t i = 0; i < N; ++i)
    out += std::string(i == 0 ? "" : i + 1 == N ? " or " : ", ") + "\"" + name(values[i]) + "\"";
  return out;
}

std::string hex(const crypto::Sha256Digest& digest) {
  char text[65];
  crypto::to_hex(digest, text);
  return text;
}

// tool_version up to its first NUL (the array is NUL-terminated when valid; if not, all 16).
std::string tool_version_string(const limit::LimitArtifact& a) {
  const auto& v = a.tool_version;
  std::size_t n = 0;
  while (n < v.size() && v[n] != '\0') ++n;
  return std::string(v.data(), n);
}

void require_finite(double value, const char* field) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument(std::string("limit artifact field ") + field +
                                " is not finite and cannot be written");
  }
}

// The fields format 3 added, as far as the JSON and the header must represent them.
void check_writable_v3(const limit::LimitArtifact& a) {
  require_finite(a.compensation.compensated_delay_s, "compensation.compensated_delay_s");
  require_finite(a.actuator.time_constant_s, "actuator.time_constant_s");
  require_finite(a.actuator.natural_frequency_hz, "actuator.natural_frequency_hz");
  require_finite(a.actuator.damping_ratio, "actuator.damping_ratio");
  require_finite(a.nominal_delay_s, "nominal_delay_s");
  if (a.interval_count < 1 || a.interval_count > limit::kMaxStableIntervals)
    throw std::invalid_argument("limit artifact interval_count " + std::to_string(a.interval_count) + " is not 1.." +
                                std::to_string(limit::kMaxStableIntervals) + " and cannot be written");
  for (const limit::DelayInterval& v : a.stable_intervals) {
    require_finite(v.lo_s, "stable_intervals");
    require_finite(v.hi_s, "stable_intervals");
  }
  if (a.actuator_count > limit::kMaxActuators)
    throw std::invalid_argument("limit artifact actuator_count " + std::to_string(a.actuator_count) + " is above " +
                                std::to_string(limit::kMaxActuators) + " and cannot be written");
  for (const double t : a.actuator_tau_s) require_finite(t, "actuator_tau_s");
}

// --- reading --------------------------------------------------------------------------------

// Reads one object's keys; every error names `context` (the file or "limit JSON") and the key.
class Reader {
 public:
  Reader(const json& object, std::string context, std::string prefix = {})
      : obj_(object), context_(std::move(context)), prefix_(std::move(prefix)) {
    if (!obj_.is_object()) fail("the top level must be a JSON object");
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw LimitFileError(context_ + ": " + what);
  }
  [[noreturn]] void fail_key(const char* key, const std::string& what) const {
    fail("key '" + prefix_ + key + "' " + what);
  }

  const json& at(const char* key) const {
    const auto it = obj_.find(key);
    if (it == obj_.end()) fail_key(key, "is missing");
    return *it;
  }

  // A JSON integer (not 1.0, not "1") in [0, max of UInt].
  template <typename UInt>
  UInt unsigned_integer(const char* key) const {
    return unsigned_integer_value<UInt>(key, at(key));
  }

  template <typename UInt>
  UInt unsigned_integer_value(const char* key, const json& v) const {
    constexpr auto kMax = std::numeric_limits<UInt>::max();
    if (!v.is_number_integer()) fail_key(key, "must be an integer");
    // A parsed non-negative integer is unsigned; one set from a C++ int is signed.
    if (v.is_number_unsigned() || v.get<std::int64_t>() >= 0) {
      const auto u = v.get<std::uint64_t>();
      if (u <= kMax) return static_cast<UInt>(u);
    }
    // Negative, or too large for the field.
    fail_key(key, "must be between 0 and " + std::to_string(kMax));
  }

  // Any JSON number; integers are accepted because people write "lambda": 4.
  double number(const char* key) const {
    const json& v = at(key);
    if (!v.is_number()) fail_key(key, "must be a number");
    return v.get<double>();
  }

  std::string string(const char* key) const {
    const json& v = at(key);
    if (!v.is_string()) fail_key(key, "must be a string");
    return v.get<std::string>();
  }

  // The object under key, read with its own known keys; errors name "key.sub".
  Reader object(const char* key, std::span<const std::string_view> known) const {
    const json& v = at(key);
    if (!v.is_object()) fail_key(key, "must be an object");
    Reader sub(v, context_, std::string(key) + ".");
    sub.refuse_unknown(known, "");
    return sub;
  }

  void refuse_unknown(std::span<const std::string_view> known, const char* what) const {
    for (const auto& item : obj_.items())
      if (std::find(known.begin(), known.end(), item.key()) == known.end())
        fail("unknown key '" + prefix_ + item.key() + "'" + what);
  }

  crypto::Sha256Digest digest(const char* key) const {
    const std::string text = string(key);
    crypto::Sha256Digest d{};
    if (!crypto::from_hex(text.data(), text.size(), d)) {
      fail_key(key, "must be 64 hexadecimal digits");
    }
    return d;
  }

 private:
  const json& obj_;
  std::string context_;
  std::string prefix_;  // "compensation." in a nested object
};

// Every key the format has. Anything else is refused: a reader of the file would take it for
// part of the limit (a "trip_threshold_ms" the firmware never sees), or it is a typo of a key.
constexpr std::array<std::string_view, 25> kKnownKeys{
    "tool",           "format_version", "tool_version",     "method",           "pade_order",     "critical_mode",
    "story_count",    "tau_cr_s",         "omega_cr_rad_s",   "margin_s",       "trip_threshold_s",
    "dt_s",           "lambda",           "substeps",         "command_order",  "target_latency_ticks",
    "compensation",   "actuator",         "nominal_delay_s",  "stable_delay_intervals_s", "actuator_tau_s",
    "model_sha256",   "integrity_sha256", "provenance",       "note"};
constexpr std::array<std::string_view, 3> kCompensationKeys{"mode", "order", "compensated_delay_s"};
constexpr std::array<std::string_view, 4> kActuatorKeys{"dynamics", "time_constant_s", "natural_frequency_hz",
                                                        "damping_ratio"};

// A name of one of `values`, or fail naming the key and the names.
template <typename Enum, std::size_t N, typename Name>
Enum named(const Reader& r, const char* key, const Enum (&values)[N], Name name) {
  const std::string text = r.string(key);
  for (Enum v : values)
    if (text == name(v)) return v;
  r.fail_key(key, "must be " + one_of(values, name));
}

// Formats before 4: refused with the way out (3 has no per-actuator thresholds; 1 and 2 certify a
// pure delay on an uncompensated loop only).
void refuse_old_format(const Reader& r, std::uint32_t version) {
  if (version == limit::kFormatVersion) return;
  if (version == 1 || version == 2)
    r.fail("format_version " + std::to_string(version) +
           " (written by rths 0.1.0 and earlier) is no longer read: format 3 also records the compensation, the actuator "
           "and the stable delay intervals it certifies. Regenerate the file from its model with rths-analyze limit "
           "MODEL --margin-s M --out FILE, with the --dt, rate, --compensation and --actuator options of the loop you run");
  if (version == 3)
    r.fail("format_version 3 (written by rths 0.2.0) is no longer read: format 4 also records a threshold per actuator "
           "(actuator_tau_s). Regenerate the file from its model with rths-analyze limit, with the options it was made with");
  r.fail_key("format_version", "is " + std::to_string(version) + ": this tool reads format " +
                                   std::to_string(limit::kFormatVersion));
}

// trip_threshold_s is derived (tau_cr_s - margin_s), so the digest leaves it out; but it is the
// number a person reads. One that disagrees with the sealed values misleads them: refused. The
// writer's value is exact; 1e-12 relative leaves room for one typed by hand from the decimals.
void check_trip_threshold(const Reader& r, const json& j, const limit::LimitArtifact& a) {
  const auto it = j.find("trip_threshold_s");
  if (it == j.end()) return;
  if (!it->is_number()) r.fail_key("trip_threshold_s", "must be a number");
  const double given = it->get<double>();
  const double derived = a.trip_threshold_s();
  const double tolerance = 1e-12 * std::max(std::abs(a.tau_cr_s), std::abs(a.margin_s));
  if (std::abs(given - derived) <= tolerance) return;
  char text[200];
  std::snprintf(text, sizeof text, "is %.17g s, but tau_cr_s - margin_s = %.17g - %.17g = %.17g s", given, a.tau_cr_s,
                a.margin_s, derived);
  r.fail_key("trip_threshold_s", std::string(text) + " (the firmware trips at the latter; regenerate the file with rths-analyze limit)");
}

limit::LimitArtifact read_artifact(const json& j, std::string context) {
  const Reader r(j, std::move(context));
  r.refuse_unknown(kKnownKeys, " (a limit artifact has only the keys rths-analyze limit writes)");
  limit::LimitArtifact a{};

  a.format_version = r.unsigned_integer<std::uint32_t>("format_version");
  refuse_old_format(r, a.format_version);

  // "tool" (rths 0.2 wrote none): which program wrote the file. Only rths-analyze writes limits.
  if (j.contains("tool") && r.string("tool") != "rths-analyze") r.fail_key("tool", "must be \"rths-analyze\"");
  const std::string version = r.string("tool_version");
  if (version.size() >= a.tool_version.size() || version.find('\0') != std::string::npos) {
    r.fail_key("tool_version", "must be at most 15 characters without NUL");
  }
  std::memcpy(a.tool_version.data(), version.data(), version.size());  // rest stays zero

  a.method = named(r, "method", kMethods, limit::method_name);

  // null means "no Pade order" (the other methods). Whether it fits the method is a value check
  // left to check_for_arming, like every other question of meaning.
  const json& pade = r.at("pade_order");
  a.pade_order = pade.is_null() ? 0 : r.unsigned_integer_value<std::uint8_t>("pade_order", pade);

  a.critical_mode = r.unsigned_integer<std::uint16_t>("critical_mode");
  a.story_count = r.unsigned_integer<std::uint32_t>("story_count");
  a.tau_cr_s = r.number("tau_cr_s");
  a.omega_cr_rad_s = r.number("omega_cr_rad_s");
  a.margin_s = r.number("margin_s");
  a.dt_s = r.number("dt_s");
  a.lambda = r.number("lambda");
  a.substeps = r.unsigned_integer<std::uint16_t>("substeps");
  a.command_order = r.unsigned_integer<std::uint8_t>("command_order");
  a.target_latency_ticks = r.unsigned_integer<std::uint8_t>("target_latency_ticks");

  const Reader c = r.object("compensation", kCompensationKeys);
  a.compensation.mode = named(c, "mode", kCompensationModes, [](model::CompensationMode m) { return model::to_string(m); });
  a.compensation.order = c.unsigned_integer<std::uint8_t>("order");
  a.compensation.compensated_delay_s = c.number("compensated_delay_s");
  const Reader act = r.object("actuator", kActuatorKeys);
  a.actuator.dynamics = named(act, "dynamics", kDynamics, [](model::ActuatorDynamics d) { return model::to_string(d); });
  a.actuator.time_constant_s = act.number("time_constant_s");
  a.actuator.natural_frequency_hz = act.number("natural_frequency_hz");
  a.actuator.damping_ratio = act.number("damping_ratio");
  a.nominal_delay_s = r.number("nominal_delay_s");

  const json& intervals = r.at("stable_delay_intervals_s");
  if (!intervals.is_array() || intervals.empty() || intervals.size() > limit::kMaxStableIntervals)
    r.fail_key("stable_delay_intervals_s",
               "must be a list of 1 to " + std::to_string(limit::kMaxStableIntervals) + " intervals [lo, hi] in seconds");
  a.interval_count = static_cast<std::uint8_t>(intervals.size());
  for (std::size_t i = 0; i < intervals.size(); ++i) {
    const json& v = intervals[i];
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
      r.fail_key("stable_delay_intervals_s", "entry " + std::to_string(i + 1) + " must be [lo, hi], two numbers");
    a.stable_intervals[i] = {v[0].get<double>(), v[1].get<double>()};
  }
  // One delay edge per actuator (the region's box), or none: [].
  const json& per = r.at("actuator_tau_s");
  if (!per.is_array() || per.size() > limit::kMaxActuators)
    r.fail_key("actuator_tau_s", "must be a list of at most " + std::to_string(limit::kMaxActuators) +
                                     " delays in seconds, one per actuator ([] for one limit for every actuator)");
  a.actuator_count = static_cast<std::uint8_t>(per.size());
  for (std::size_t i = 0; i < per.size(); ++i) {
    if (!per[i].is_number()) r.fail_key("actuator_tau_s", "entry " + std::to_string(i + 1) + " must be a number");
    a.actuator_tau_s[i] = per[i].get<double>();
  }

  a.model_sha256 = r.digest("model_sha256");
  a.integrity_sha256 = r.digest("integrity_sha256");
  check_trip_threshold(r, j, a);
  return a;
}

// --- header generation ----------------------------------------------------------------------

std::string hex_float(double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", value);
  return buf;
}

std::string decimal(double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", value);
  return buf;
}

std::string char_literal(char c) {
  if (c == '\0') return "0";  // the padding after the terminator; short to keep the line short
  if (c == '\'' || c == '\\') return std::string("'\\") + c + "'";
  const auto u = static_cast<unsigned char>(c);
  if (u >= 0x20 && u < 0x7f) return std::string("'") + c + "'";
  char buf[8];
  std::snprintf(buf, sizeof buf, "'\\x%02x'", static_cast<unsigned>(u));
  return buf;
}

std::string byte_list(const crypto::Sha256Digest& d) {
  std::string out = "{{";
  for (std::size_t i = 0; i < d.size(); ++i) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "0x%02x", static_cast<unsigned>(d[i]));
    if (i > 0) out += (i % 8 == 0) ? ",\n      " : ", ";
    out += buf;
  }
  return out + "}}";
}

std::string method_literal(limit::Method m) {
  for (limit::Method known : kMethods) {
    if (m != known) continue;
    std::string name = limit::method_name(m);
    std::replace(name.begin(), name.end(), '-', '_');
    return "rths::limit::Method::" + name;
  }
  // Keep an unknown byte as it is: the header must reproduce the artifact, and
  // check_for_arming will refuse it.
  return "static_cast<rths::limit::Method>(" + std::to_string(static_cast<unsigned>(m)) + ")";
}

// Control characters (a newline would end the comment) become '?'. The caller quotes the
// result, so a trailing backslash cannot splice the next line into the comment.
std::string comment_safe(std::string_view text) {
  std::string out(text);
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  return out;
}

}  // namespace

nlohmann::json limit_to_json(const limit::LimitArtifact& a, const nlohmann::json& provenance) {
  require_finite(a.tau_cr_s, "tau_cr_s");
  require_finite(a.omega_cr_rad_s, "omega_cr_rad_s");
  require_finite(a.margin_s, "margin_s");
  require_finite(a.dt_s, "dt_s");
  require_finite(a.lambda, "lambda");
  check_writable_v3(a);

  json j = json::object();
  j["tool"] = "rths-analyze";
  j["format_version"] = a.format_version;
  j["tool_version"] = tool_version_string(a);
  const char* method = limit::method_name(a.method);
  if (method == nullptr)
    throw std::invalid_argument("limit artifact method byte " + std::to_string(static_cast<unsigned>(a.method)) +
                                " names no method");
  j["method"] = method;
  // Only discrete-pade has an order. A non-zero one under another method would be lost as null;
  // write it so the integrity digest still fails or passes exactly as for the binary artifact.
  j["pade_order"] = a.method != limit::Method::discrete_pade && a.pade_order == 0 ? json(nullptr) : json(a.pade_order);
  j["critical_mode"] = a.critical_mode;
  j["story_count"] = a.story_count;
  j["tau_cr_s"] = a.tau_cr_s;
  j["omega_cr_rad_s"] = a.omega_cr_rad_s;
  j["margin_s"] = a.margin_s;
  j["trip_threshold_s"] = a.trip_threshold_s();
  j["dt_s"] = a.dt_s;
  j["lambda"] = a.lambda;
  j["substeps"] = a.substeps;
  j["command_order"] = a.command_order;
  j["target_latency_ticks"] = a.target_latency_ticks;
  j["compensation"] = {{"mode", model::to_string(a.compensation.mode)},
                       {"order", a.compensation.order},
                       {"compensated_delay_s", a.compensation.compensated_delay_s}};
  j["actuator"] = {{"dynamics", model::to_string(a.actuator.dynamics)},
                   {"time_constant_s", a.actuator.time_constant_s},
                   {"natural_frequency_hz", a.actuator.natural_frequency_hz},
                   {"damping_ratio", a.actuator.damping_ratio}};
  j["nominal_delay_s"] = a.nominal_delay_s;
  json intervals = json::array();
  for (int i = 0; i < a.interval_count && i < limit::kMaxStableIntervals; ++i)
    intervals.push_back({a.stable_intervals[static_cast<std::size_t>(i)].lo_s, a.stable_intervals[static_cast<std::size_t>(i)].hi_s});
  j["stable_delay_intervals_s"] = intervals;
  json per = json::array();
  for (int i = 0; i < a.actuator_count && i < limit::kMaxActuators; ++i) per.push_back(a.actuator_tau_s[static_cast<std::size_t>(i)]);
  j["actuator_tau_s"] = per;
  j["model_sha256"] = hex(a.model_sha256);
  j["integrity_sha256"] = hex(a.integrity_sha256);
  j["provenance"] = provenance;
  j["note"] =
      "integrity_sha256 covers every field except provenance, note and trip_threshold_s "
      "(which is derived: tau_cr_s - margin_s); provenance is informational and unprotected.";
  return j;
}

limit::LimitArtifact limit_from_json(const nlohmann::json& object) {
  return read_artifact(object, "limit JSON");
}

limit::LimitArtifact read_limit_file(const std::string& path) {
  const std::string context = "limit file '" + path + "'";
  std::string text;
  try {
    text = read_small_file(path, "the file");
  } catch (const InputFileError& e) {
    throw LimitFileError(context + ": " + e.what());
  }
  return parse_limit_text(text, context);
}

limit::LimitArtifact parse_limit_text(std::string_view text, const std::string& context) {
  // A key given twice: the parser keeps the last, a person reads the first (a "margin_s": 0.0 put
  // before the real one). Refused, in any object of the file. One set of keys per open object.
  std::vector<std::set<std::string>> open_objects;
  const auto refuse_duplicates = [&](int /*depth*/, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) open_objects.emplace_back();
    if (event == Event::object_end && !open_objects.empty()) open_objects.pop_back();
    if (event == Event::key && !open_objects.empty() && !open_objects.back().insert(parsed.get<std::string>()).second)
      throw LimitFileError(context + ": key '" + parsed.get<std::string>() +
                           "' appears twice in one object (which one is meant? give each key once)");
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text, refuse_duplicates);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for a number too large
    throw LimitFileError(context + ": not valid JSON: " + e.what());
  }
  return read_artifact(j, context);
}

std::string limit_to_header(const limit::LimitArtifact& a, std::string_view model_source, std::string_view symbol) {
  const auto ident_char = [](char c, bool first) {
    return c == '_' || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (!first && c >= '0' && c <= '9');
  };
  bool ident = !symbol.empty();
  for (std::size_t i = 0; i < symbol.size(); ++i) ident = ident && ident_char(symbol[i], i == 0);
  if (!ident) throw std::invalid_argument("header symbol '" + std::string(symbol) + "' is not a C++ identifier");
  struct Field {
    const char* name;
    double value;
  };
  const Field doubles[] = {{"tau_cr_s", a.tau_cr_s},
                           {"omega_cr_rad_s", a.omega_cr_rad_s},
                           {"margin_s", a.margin_s},
                           {"dt_s", a.dt_s},
                           {"lambda", a.lambda}};
  for (const Field& f : doubles) require_finite(f.value, f.name);
  check_writable_v3(a);

  std::ostringstream out;
  out << "// Generated by rths-analyze " << rths::kVersion << " from model \""
      << comment_safe(model_source) << "\".\n"
      << "// Limit computed by rths-analyze " << comment_safe(tool_version_string(a))
      << ". Do not edit: any change breaks integrity_sha256 and the\n"
      << "// firmware refuses to arm. Regenerate from the model instead.\n"
      << "// Trip threshold: " << decimal(a.trip_threshold_s()) << " s (tau_cr_s - margin_s).\n"
      << "#pragma once\n\n"
      << "#include \"rths/limit/limit_artifact.hpp\"\n\n"
      << "namespace rths::generated {\n\n"
      << "inline constexpr rths::limit::LimitArtifact " << symbol << " = {\n"
      << "    .format_version = " << a.format_version << "u,\n"
      << "    .tool_version = {{";
  for (std::size_t i = 0; i < a.tool_version.size(); ++i) {
    out << (i > 0 ? ", " : "") << char_literal(a.tool_version[i]);
  }
  out << "}},\n"
      << "    .method = " << method_literal(a.method) << ",\n"
      << "    .pade_order = " << static_cast<unsigned>(a.pade_order) << ",\n"
      << "    .critical_mode = " << a.critical_mode << ",\n"
      << "    .story_count = " << a.story_count << "u,\n";
  for (const Field& f : doubles) {
    out << "    ." << f.name << " = " << hex_float(f.value) << ",  // " << decimal(f.value)
        << "\n";
  }
  out << "    .substeps = " << a.substeps << ",\n"
      << "    .command_order = " << static_cast<unsigned>(a.command_order) << ",\n"
      << "    .target_latency_ticks = " << static_cast<unsigned>(a.target_latency_ticks) << ",\n";
  const auto number = [](double v) { return hex_float(v) + " /* " + decimal(v) + " */"; };
  std::string dynamics = model::to_string(a.actuator.dynamics);
  std::replace(dynamics.begin(), dynamics.end(), '-', '_');
  out << "    .compensation = {.mode = rths::model::CompensationMode::" << model::to_string(a.compensation.mode)
      << ", .order = " << a.compensation.order << ",\n"
      << "                     .compensated_delay_s = " << number(a.compensation.compensated_delay_s) << "},\n"
      << "    .actuator = {.dynamics = rths::model::ActuatorDynamics::" << dynamics << ",\n"
      << "                 .time_constant_s = " << number(a.actuator.time_constant_s) << ",\n"
      << "                 .natural_frequency_hz = " << number(a.actuator.natural_frequency_hz) << ",\n"
      << "                 .damping_ratio = " << number(a.actuator.damping_ratio) << "},\n"
      << "    .nominal_delay_s = " << number(a.nominal_delay_s) << ",\n"
      << "    .interval_count = " << static_cast<unsigned>(a.interval_count) << ",\n"
      << "    .stable_intervals = {{";
  for (int i = 0; i < a.interval_count; ++i) {
    const limit::DelayInterval& v = a.stable_intervals[static_cast<std::size_t>(i)];
    out << (i > 0 ? "," : "") << "\n        {" << number(v.lo_s) << ", " << number(v.hi_s) << "}";
  }
  out << "}},\n";
  out << "    .actuator_count = " << static_cast<unsigned>(a.actuator_count) << ",\n"
      << "    .actuator_tau_s = {{";
  for (int i = 0; i < limit::kMaxActuators; ++i) out << (i > 0 ? ", " : "") << number(a.actuator_tau_s[static_cast<std::size_t>(i)]);
  out << "}},\n";
  out << "    .model_sha256 = " << byte_list(a.model_sha256) << ",\n"
      << "    .integrity_sha256 = " << byte_list(a.integrity_sha256) << ",\n"
      << "};\n\n"
      << "}  // namespace rths::generated\n";
  return out.str();
}

FileReplacement::FileReplacement(std::string path) : path_(std::move(path)) {
  // Same directory as the target, so rename() stays within one file system and is atomic.
  static std::atomic<unsigned> counter{0};
  for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt) {
    tmp_ = path_ + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
    // O_EXCL: never clobber somebody else's file; 0666 lets the umask decide, as for any file.
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ < 0 && errno != EEXIST) break;
  }
  if (fd_ < 0) {
    tmp_.clear();  // nothing of ours to remove
    fail("creating temporary file");
  }
}

FileReplacement::~FileReplacement() { discard(); }

void FileReplacement::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  tmp_.clear();
}

void FileReplacement::fail(const char* step) {
  const int err = errno;
  discard();
  throw std::runtime_error("cannot write '" + path_ + "': " + step + ": " + std::strerror(err));
}

void FileReplacement::append(std::string_view text) {
  buffer_.append(text);
  if (buffer_.size() >= (1u << 16)) flush();
}

void FileReplacement::flush() {
  const char* p = buffer_.data();
  std::size_t left = buffer_.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("writing temporary file");
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  buffer_.clear();
}

std::string FileReplacement::finish() {
  flush();
  // Without fsync a crash after rename could leave an empty file under the final name.
  if (::fsync(fd_) != 0) fail("flushing temporary file");
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("closing temporary file");
  return std::exchange(tmp_, std::string());
}

void FileReplacement::commit() {
  const std::string tmp = finish();
  if (std::rename(tmp.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot write '" + path_ + "': renaming temporary file: " + std::strerror(err));
  }
}

std::string write_temporary_beside(const std::string& path, std::string_view content) {
  FileReplacement f(path);
  f.append(content);
  return f.finish();
}

void write_file_atomically(const std::string& path, std::string_view content) {
  FileReplacement f(path);
  f.append(content);
  f.commit();
}

}  // namespace rths::analysis
