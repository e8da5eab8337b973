// Checks of the files a command reads and writes, before it opens any output for writing.
#pragma once

#include <string>
#include <vector>

namespace latctl::config {

struct NamedPath {
  std::string option;  // e.g. "--in"
  std::string path;    // "-" (stdin / stdout) is never compared
};

// Throws ConfigError when an output names the same file as an input or another output (same device and inode, so
// links and other spellings of one path count): "--out F is the same file as --in F: refusing to overwrite it".
// Outputs that do not exist yet cannot be any input.
void refuse_same_files(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs);

}  // namespace latctl::config
