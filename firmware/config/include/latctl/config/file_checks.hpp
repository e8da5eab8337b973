// Checks of the files a command reads and writes, before it opens any output for writing.
#pragma once

#include <string>
#include <string_view>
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

// Throws ConfigError "WHAT PATH: is a directory" when an input file names a folder, so that the error says so
// instead of "cannot parse" or a missing section. `what` is the option or key (e.g. "--vehicle",
// "f.toml: [firmware] vehicle ="). Empty paths and "-" pass.
void refuse_directory(std::string_view what, const std::string& path);

// For a command that writes a folder (`--out DIR`) whose files are too many to list (a suite's run folders): throws
// ConfigError when an input is DIR itself or lies anywhere inside DIR with one of the `names` the command writes
// there ("--out D would overwrite --vehicle D/a/trace.csv: refusing"). Paths are compared after resolving links.
void refuse_inputs_in_output_dir(const std::vector<NamedPath>& inputs, const NamedPath& out_dir,
                                 const std::vector<std::string>& names);

}  // namespace latctl::config
