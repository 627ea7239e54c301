#pragma once
// Writing a command's output files as one set: everything is computed first, then written so
// that a failed run leaves every existing file as it was, and two runs writing the same files
// never leave a mix of the two.

#include <string>
#include <utility>
#include <vector>

namespace rths::analysis {

using OutputFiles = std::vector<std::pair<std::string, std::string>>;  // path (or name in dir), content

// Writes every file of the set or none:
//   1. each content goes to a temporary file beside its target, flushed to disk (a failure here
//      removes the temporaries and changes nothing);
//   2. a target that exists and is not a regular file (a directory, a device) refuses the set;
//   3. under an exclusive lock (flock) on each target directory, every existing target is kept
//      as a hard link, then the temporaries are renamed into place; if a rename fails, the
//      targets already replaced get their old files back (or are removed, if they had none);
//   4. the links are removed.
// The directories must exist. Throws std::runtime_error naming the path and the step.
void write_file_set(const OutputFiles& files);

// Creates dir if needed and writes the files (names relative to dir) as one set.
void write_outputs(const std::string& dir, const OutputFiles& files);

}  // namespace rths::analysis
