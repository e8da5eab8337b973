// Same-file refusal by device and inode.
#include "latctl/config/file_checks.hpp"

#include <sys/stat.h>

#include <cstddef>

#include "latctl/config/toml_section.hpp"

namespace latctl::config {

namespace {

bool same_file(const std::string& a, const std::string& b) {
  if (a == "-" || b == "-" || a.empty() || b.empty()) return false;
  struct stat sa {};
  struct stat sb {};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

}  // namespace

void refuse_same_files(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const NamedPath& out = outputs[i];
    for (const NamedPath& in : inputs) {
      if (same_file(out.path, in.path)) {
        throw ConfigError(out.option + " " + out.path + " is the same file as " + in.option + " " + in.path +
                          ": refusing to overwrite it");
      }
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (same_file(out.path, outputs[j].path)) {
        throw ConfigError(out.option + " " + out.path + " is the same file as " + outputs[j].option + " " +
                          outputs[j].path + ": each output needs its own file");
      }
    }
  }
}

}  // namespace latctl::config
