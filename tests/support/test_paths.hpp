// Where tests find the repository, the built binaries, Debian's python and the shared real CAN data.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace latctl::test {

[[nodiscard]] std::filesystem::path source_dir();
[[nodiscard]] std::filesystem::path bin_dir();
// How to start the project binary NAME of bin_dir(): its path, preceded in a cross build by the emulator that runs
// target binaries on the build machine (CMAKE_CROSSCOMPILING_EMULATOR: qemu-user for aarch64), since a test that
// runs under the emulator starts its children natively. program() is the shell form for run_command,
// program_argv() the argument vector for posix_spawn.
[[nodiscard]] std::string program(const std::string& name);
[[nodiscard]] std::vector<std::string> program_argv(const std::string& name);
[[nodiscard]] std::string python();  // /usr/bin/python3 unless configured otherwise
[[nodiscard]] std::filesystem::path vehicle_config(const std::string& name);  // firmware/config/vehicles/NAME.toml
// The parameter declarations as the build writes them for scripts (BIN/../share/latctl/params.json); a test that
// reads it depends on the latctl_params_json target.
[[nodiscard]] std::filesystem::path params_json();

// $LATCTL_CAN_DATA, else ../shared/data/can; nullopt when that folder is absent (tests then GTEST_SKIP with a
// message naming the folder).
[[nodiscard]] std::optional<std::filesystem::path> can_data_dir();
[[nodiscard]] std::string can_data_missing_message();

// Runs a shell command, returns its exit status and captured stdout (stderr merged when merge_stderr).
struct CommandResult {
  int exit_code = -1;
  std::string output;
};
[[nodiscard]] CommandResult run_command(const std::string& command, bool merge_stderr = true);

}  // namespace latctl::test
