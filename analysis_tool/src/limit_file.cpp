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

constexpr const char* kPadeName = "discrete-pade";
constexpr const char* kExactName = "discrete-exact";
constexpr const char* kMultiRateName = "multi-rate-lifted";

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

// --- reading --------------------------------------------------------------------------------

// Reads one object's keys; every error names `context` (the file or "limit JSON") and the key.
class Reader {
 public:
  Reader(const json& object, std::string context) : obj_(object), context_(std::move(context)) {
    if (!obj_.is_object()) fail("the top level must be a JSON object");
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw LimitFileError(context_ + ": " + what);
  }
  [[noreturn]] void fail_key(const char* key, const std::string& what) const {
    fail("key '" + std::string(key) + "' " + what);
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
    if (v.is_number_unsigned()) {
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
};

// Every key the format has. Anything else is refused: a reader of the file would take it for
// part of the limit (a "trip_threshold_ms" the firmware never sees), or it is a typo of a key.
constexpr std::array<std::string_view, 19> kKnownKeys{
    "format_version", "tool_version", "method",           "pade_order",     "critical_mode",
    "story_count",    "tau_cr_s",     "omega_cr_rad_s",   "margin_s",       "trip_threshold_s",
    "dt_s",           "lambda",       "substeps",         "command_order",  "target_latency_ticks",
    "model_sha256",   "integrity_sha256", "provenance",   "note"};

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
  for (const auto& item : j.items())
    if (std::find(kKnownKeys.begin(), kKnownKeys.end(), item.key()) == kKnownKeys.end())
      r.fail("unknown key '" + item.key() + "' (a limit artifact has only the keys rths-analyze limit writes)");
  limit::LimitArtifact a{};

  a.format_version = r.unsigned_integer<std::uint32_t>("format_version");

  const std::string version = r.string("tool_version");
  if (version.size() >= a.tool_version.size() || version.find('\0') != std::string::npos) {
    r.fail_key("tool_version", "must be at most 15 characters without NUL");
  }
  std::memcpy(a.tool_version.data(), version.data(), version.size());  // rest stays zero

  const std::string method = r.string("method");
  if (method == kPadeName) {
    a.method = limit::Method::discrete_pade;
  } else if (method == kExactName) {
    a.method = limit::Method::discrete_exact;
  } else if (method == kMultiRateName) {
    a.method = limit::Method::multi_rate_lifted;
  } else {
    r.fail_key("method", std::string("must be \"") + kPadeName + "\", \"" + kExactName + "\" or \"" +
                             kMultiRateName + "\"");
  }

  // null means "no Pade order" (discrete-exact). Whether it fits the method is a value check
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
  if (a.format_version == 1) {
    // Version 1 had no rate fields: read it as single rate, so that the firmware's refusal
    // names the format version rather than a missing key.
    a.substeps = 1;
  } else {
    a.substeps = r.unsigned_integer<std::uint16_t>("substeps");
    a.command_order = r.unsigned_integer<std::uint8_t>("command_order");
    a.target_latency_ticks = r.unsigned_integer<std::uint8_t>("target_latency_ticks");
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
  switch (m) {
    case limit::Method::discrete_pade:
      return "rths::limit::Method::discrete_pade";
    case limit::Method::discrete_exact:
      return "rths::limit::Method::discrete_exact";
    case limit::Method::multi_rate_lifted:
      return "rths::limit::Method::multi_rate_lifted";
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

  json j = json::object();
  j["format_version"] = a.format_version;
  j["tool_version"] = tool_version_string(a);
  switch (a.method) {
    case limit::Method::discrete_pade:
      j["method"] = kPadeName;
      j["pade_order"] = a.pade_order;
      break;
    case limit::Method::discrete_exact:
    case limit::Method::multi_rate_lifted:
      j["method"] = a.method == limit::Method::discrete_exact ? kExactName : kMultiRateName;
      // A non-zero order would be lost as null; write it so the integrity digest still fails
      // or passes exactly as it does for the binary artifact.
      j["pade_order"] = a.pade_order == 0 ? json(nullptr) : json(a.pade_order);
      break;
    default:
      throw std::invalid_argument("limit artifact method byte " +
                                  std::to_string(static_cast<unsigned>(a.method)) +
                                  " names no method");
  }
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
