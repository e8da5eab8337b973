// Same-file refusal by device and inode.
#include "latctl/config/file_checks.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cstddef>
#include <filesystem>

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

void refuse_directory(std::string_view what, const std::string& path) {
  if (path.empty() || path == "-") return;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw ConfigError((what.empty() ? std::string() : std::string(what) + " ") + path + ": is a directory");
  }
}

void refuse_inputs_in_output_dir(const std::vector<NamedPath>& inputs, const NamedPath& out_dir,
                                 const std::vector<std::string>& names) {
  namespace fs = std::filesystem;
  if (out_dir.path.empty()) return;
  std::error_code ec;
  const fs::path dir = fs::weakly_canonical(out_dir.path, ec);
  if (ec) return;
  for (const NamedPath& in : inputs) {
    if (in.path.empty() || in.path == "-") continue;
    const fs::path p = fs::weakly_canonical(in.path, ec);
    if (ec) continue;
    if (p == dir) {
      throw ConfigError(out_dir.option + " " + out_dir.path + " is " + in.option + " " + in.path +
                        ": refusing to write into an input");
    }
    const auto [d, q] = std::mismatch(dir.begin(), dir.end(), p.begin(), p.end());
    if (d != dir.end()) continue;  // not inside DIR
    const std::string name = p.filename().string();
    for (const std::string& n : names) {
      if (n == name) {
        throw ConfigError(out_dir.option + " " + out_dir.path + " would overwrite " + in.option + " " + in.path +
                          ": refusing (each run writes " + n + " there)");
      }
    }
  }
}

}  // namespace latctl::config
