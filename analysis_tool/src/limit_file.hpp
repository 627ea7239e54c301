#pragma once
// Host-side forms of the limit artifact (rths/limit/limit_artifact.hpp):
//   - JSON, for people and for tools that load the limit at run time;
//   - a generated C++ header, for firmware builds that compile the limit in.
// Both carry every field bit for bit, so the integrity digest sealed by the analysis tool still
// verifies after a round trip. Neither reader nor writer verifies integrity: that is
// limit::check_for_arming's job, done where the limit is enforced.

#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "rths/limit/limit_artifact.hpp"

namespace rths::analysis {

// A limit file (or JSON object) that cannot be read: unreadable file, bad JSON, or a key that
// is missing or has the wrong type or range. The message names the file and the key.
class LimitFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// JSON text form. Keys: format_version, tool_version, method ("discrete-pade" /
// "discrete-exact"), pade_order (null for discrete-exact), critical_mode, story_count,
// tau_cr_s, omega_cr_rad_s, margin_s, trip_threshold_s (derived: tau_cr_s - margin_s),
// dt_s, lambda, model_sha256 and integrity_sha256 (64 lowercase hex digits), provenance (the
// given value, verbatim) and note (says provenance is not covered by the integrity digest).
// Doubles are written with enough digits to read back to the same bits.
// Throws std::invalid_argument if a double is not finite (JSON has no inf/NaN, and such an
// artifact could never arm anyway) or the method byte names no method.
nlohmann::json limit_to_json(const limit::LimitArtifact& artifact,
                             const nlohmann::json& provenance);

// Inverse of limit_to_json. Checks presence, type and range of every key (integers must be
// integers that fit their field; tool_version at most 15 characters; digests 64 hex digits),
// refuses a key the format does not have, and a trip_threshold_s (optional, not sealed) that
// disagrees with tau_cr_s - margin_s by more than 1e-12 relative, naming both values. It does not
// check the values' meaning or the integrity digest. Throws LimitFileError naming the key.
limit::LimitArtifact limit_from_json(const nlohmann::json& object);

// Reads and parses a JSON limit file: a regular file of at most 16 MiB (read_small_file). Throws
// LimitFileError naming the path (and the key, for content errors).
limit::LimitArtifact read_limit_file(const std::string& path);

// The same from a limit file's text; `context` names it in the errors (e.g. "limit file 'x.json'").
// A key given twice in one object is refused (the JSON parser would keep the last).
limit::LimitArtifact parse_limit_text(std::string_view text, const std::string& context);

// A self-contained C++20 header defining
//   namespace rths::generated { inline constexpr rths::limit::LimitArtifact kLimitArtifact; }
// Doubles are written as hex-float literals (exact bits) with a decimal comment; digests as
// byte lists. model_source (e.g. the model file path) goes into the leading comment; it is
// sanitised so it cannot end the comment. Throws std::invalid_argument on a non-finite double.
// symbol: the constant's name in rths::generated (a C++ identifier; std::invalid_argument if not),
// so that one program can hold two artifacts (the bare-metal example: single and multi-rate).
std::string limit_to_header(const limit::LimitArtifact& artifact, std::string_view model_source,
                            std::string_view symbol = "kLimitArtifact");

// Replaces path with content so that readers see either the old file or the complete new one:
// writes a temporary file in the same directory, flushes it to disk, then renames it over
// path. On failure the temporary file is removed and std::runtime_error names the path.
// Several files that belong together: write_file_set (output_dir.hpp).
void write_file_atomically(const std::string& path, std::string_view content);

// The first half of that: content in a new temporary file beside path (created exclusively,
// flushed to disk), whose name it returns; the caller renames or removes it. On failure nothing
// is left and std::runtime_error names the path.
std::string write_temporary_beside(const std::string& path, std::string_view content);

// The same for a file written in pieces (rths-log decode, as long as its log): append() goes to a
// temporary file beside path; commit() flushes it to disk and renames it over path. Destroyed
// without commit() (a failed run), it removes the temporary file and path stays as it was.
// Every failure is std::runtime_error naming path, the temporary file removed.
class FileReplacement {
 public:
  explicit FileReplacement(std::string path);
  FileReplacement(const FileReplacement&) = delete;
  FileReplacement& operator=(const FileReplacement&) = delete;
  ~FileReplacement();

  void append(std::string_view text);  // buffered: 64 KiB at a time
  void commit();
  // Flushes and closes the temporary file and hands it over: returns its name, for the caller to
  // rename or remove (write_file_set).
  std::string finish();

 private:
  void flush();
  [[noreturn]] void fail(const char* step);
  void discard() noexcept;

  std::string path_, tmp_;
  int fd_ = -1;
  std::string buffer_;
};

}  // namespace rths::analysis
