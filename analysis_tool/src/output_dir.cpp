#include "output_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "limit_file.hpp"

namespace rths::analysis {
namespace {

[[noreturn]] void fail(const std::string& path, const char* step, int err) {
  throw std::runtime_error("cannot write '" + path + "': " + step + ": " + std::strerror(err));
}

// Exclusive flock on each directory for the object's lifetime (released by close).
class DirectoryLocks {
 public:
  explicit DirectoryLocks(const std::set<std::string>& dirs) {
    for (const std::string& d : dirs) {  // a set: always the same order, so two writers cannot deadlock
      const int fd = ::open(d.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
      if (fd < 0) fail(d, "opening the directory to lock it", errno);
      fds_.push_back(fd);
      while (::flock(fd, LOCK_EX) != 0) {
        if (errno != EINTR) fail(d, "locking the directory", errno);
      }
    }
  }
  ~DirectoryLocks() {
    for (int fd : fds_) ::close(fd);
  }
  DirectoryLocks(const DirectoryLocks&) = delete;
  DirectoryLocks& operator=(const DirectoryLocks&) = delete;

 private:
  std::vector<int> fds_;
};

struct Entry {
  std::string target, temporary, backup;  // backup empty: the target did not exist
};

void remove_all(const std::vector<Entry>& entries, bool temporaries, bool backups) {
  for (const Entry& e : entries) {
    if (temporaries && !e.temporary.empty()) ::unlink(e.temporary.c_str());
    if (backups && !e.backup.empty()) ::unlink(e.backup.c_str());
  }
}

}  // namespace

void write_file_set(const OutputFiles& files) {
  std::vector<Entry> entries;
  entries.reserve(files.size());
  try {
    for (const auto& [path, content] : files) entries.push_back({path, write_temporary_beside(path, content), {}});
  } catch (...) {
    remove_all(entries, true, false);
    throw;
  }
  std::set<std::string> dirs;
  for (const Entry& e : entries) {
    const std::filesystem::path parent = std::filesystem::path(e.target).parent_path();
    dirs.insert(parent.empty() ? std::string(".") : parent.string());
  }
  static std::atomic<unsigned> counter{0};
  try {
    const DirectoryLocks locks(dirs);
    for (Entry& e : entries) {
      struct stat st {};
      if (::lstat(e.target.c_str(), &st) != 0) {
        if (errno != ENOENT) fail(e.target, "reading the existing file", errno);
        continue;
      }
      if (!S_ISREG(st.st_mode)) fail(e.target, "the existing entry is not a regular file", EISDIR);
      e.backup = e.target + ".keep." + std::to_string(::getpid()) + "." + std::to_string(counter++);
      if (::link(e.target.c_str(), e.backup.c_str()) != 0) {
        const int err = errno;
        e.backup.clear();
        fail(e.target, "keeping the existing file", err);
      }
    }
    for (std::size_t i = 0; i < entries.size(); ++i) {
      if (std::rename(entries[i].temporary.c_str(), entries[i].target.c_str()) == 0) {
        entries[i].temporary.clear();
        continue;
      }
      const int err = errno;
      for (std::size_t j = 0; j < i; ++j) {  // put back what this set replaced
        const Entry& done = entries[j];
        if (done.backup.empty()) {
          ::unlink(done.target.c_str());
        } else if (std::rename(done.backup.c_str(), done.target.c_str()) == 0) {
          entries[j].backup.clear();
        }
      }
      fail(entries[i].target, "renaming the temporary file", err);
    }
  } catch (...) {
    remove_all(entries, true, true);
    throw;
  }
  remove_all(entries, false, true);
}

void write_outputs(const std::string& dir, const OutputFiles& files) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create output directory " + dir + ": " + ec.message());
  OutputFiles in_dir;
  in_dir.reserve(files.size());
  for (const auto& [name, content] : files) in_dir.emplace_back(dir + "/" + name, content);
  write_file_set(in_dir);
}

}  // namespace rths::analysis
