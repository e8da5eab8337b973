#include "support/test_paths.hpp"

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace latctl::test {

std::filesystem::path source_dir() { return LATCTL_SOURCE_DIR; }
std::filesystem::path bin_dir() { return LATCTL_BIN_DIR; }

std::vector<std::string> program_argv(const std::string& name) {
  std::vector<std::string> argv;
  std::istringstream emulator(LATCTL_TEST_EMULATOR);  // space-separated words; empty in a native build
  for (std::string word; emulator >> word;) argv.push_back(word);
  argv.push_back((bin_dir() / name).string());
  return argv;
}

std::string program(const std::string& name) {
  std::string command;
  for (const std::string& word : program_argv(name)) command += (command.empty() ? "" : " ") + word;
  return command;
}
std::string python() { return LATCTL_PYTHON; }

std::filesystem::path vehicle_config(const std::string& name) {
  return source_dir() / "firmware" / "config" / "vehicles" / (name + ".toml");
}

std::filesystem::path params_json() { return bin_dir().parent_path() / "share" / "latctl" / "params.json"; }

static std::filesystem::path can_data_candidate() {
  if (const char* env = std::getenv("LATCTL_CAN_DATA"); env && *env) return env;
  return LATCTL_CAN_DATA_FALLBACK;
}

std::optional<std::filesystem::path> can_data_dir() {
  const auto p = can_data_candidate();
  std::error_code ec;
  if (std::filesystem::is_directory(p, ec)) return p;
  return std::nullopt;
}

std::string can_data_missing_message() {
  return "real CAN data folder not found at '" + can_data_candidate().string() +
         "' (set LATCTL_CAN_DATA to the shared/data/can folder)";
}

CommandResult run_command(const std::string& command, bool merge_stderr) {
  CommandResult r;
  const std::string full = command + (merge_stderr ? " 2>&1" : "");
  FILE* pipe = popen(full.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace latctl::test
