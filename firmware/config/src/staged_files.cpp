// Stage, fsync, rename: the implementation behind staged_files.hpp.
#include "latctl/config/staged_files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "latctl/config/toml_section.hpp"

namespace latctl::config {

namespace fs = std::filesystem;

namespace {

std::string named(std::string_view option, const std::string& path) {
  return option.empty() ? path : std::string(option) + " " + path;
}

// Flushes a file's (or a folder's) data to the disk; the rename is only durable once both are.
bool sync_path(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0 || (directory && errno == EINVAL);  // some file systems cannot sync a folder
  ::close(fd);
  return ok;
}

std::string folder_of(const std::string& target) {
  const fs::path p(target);
  return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

}  // namespace

StagedFiles::~StagedFiles() {
  std::error_code ec;
  for (const Staged& s : staged_) fs::remove(s.temp, ec);
}

std::string StagedFiles::stage(const std::string& target, std::string_view option) {
  if (target.empty() || target == "-") return target;
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw ConfigError(named(option, target) + ": is a directory");
  // A device, FIFO or socket (/dev/null, /dev/stdout, a pipe to a consumer) holds no bytes to keep, and a rename
  // onto it would replace the node itself (run as root, `--out /dev/null` turned /dev/null into a regular file):
  // it is written directly, never staged.
  const fs::file_status status = fs::status(target, ec);
  if (!ec && fs::exists(status) && !fs::is_regular_file(status)) return target;
  // A symbolic link: staged beside the file it names, so that the rename replaces that file and keeps the link.
  std::string real = target;
  if (fs::is_symlink(fs::symlink_status(target, ec))) {
    const fs::path resolved = fs::weakly_canonical(target, ec);
    if (!ec) real = resolved.string();
  }
  const std::string dir = folder_of(real);
  if (!fs::is_directory(dir, ec)) {
    throw ConfigError(named(option, target) + ": folder '" + dir + "' does not exist");
  }
  static std::atomic<unsigned long> serial{0};
  std::string temp = real + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(serial.fetch_add(1));
  staged_.push_back({temp, real});
  return temp;
}

std::string StagedFiles::stage_text(const std::string& target, std::string_view text, std::string_view option) {
  std::string temp = stage(target, option);
  if (temp.empty() || temp == "-") throw ConfigError(named(option, target) + ": needs a file name");
  std::ofstream f(temp, std::ios::binary | std::ios::trunc);
  if (f) f.write(text.data(), static_cast<std::streamsize>(text.size()));
  f.close();
  if (!f) throw std::runtime_error(named(option, target) + ": cannot write (temporary " + temp + ")");
  return temp;
}

void StagedFiles::commit() {
  for (const Staged& s : staged_) {
    if (!sync_path(s.temp, false)) {
      throw std::runtime_error(s.target + ": cannot flush " + s.temp + " to the disk: " + std::strerror(errno));
    }
  }
  std::vector<std::string> folders;
  while (!staged_.empty()) {
    const Staged s = staged_.front();
    std::error_code ec;
    fs::rename(s.temp, s.target, ec);
    if (ec) throw std::runtime_error(s.target + ": cannot rename " + s.temp + " onto it: " + ec.message());
    staged_.erase(staged_.begin());
    const std::string dir = folder_of(s.target);
    bool seen = false;
    for (const std::string& f : folders) seen = seen || f == dir;
    if (!seen) folders.push_back(dir);
  }
  for (const std::string& dir : folders) {
    if (!sync_path(dir, true)) {
      throw std::runtime_error(dir + ": cannot flush the folder to the disk: " + std::strerror(errno));
    }
  }
}

void write_file_atomically(const std::string& path, std::string_view text, bool keep_unchanged,
                           std::string_view option) {
  if (keep_unchanged) {
    std::ifstream old(path, std::ios::binary);
    if (old) {
      std::ostringstream prev;
      prev << old.rdbuf();
      if (prev.str() == text) return;
    }
  }
  StagedFiles staged;
  staged.stage_text(path, text, option);
  staged.commit();
}

}  // namespace latctl::config
