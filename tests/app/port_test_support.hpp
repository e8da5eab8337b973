// Helpers shared by the port tests: a scratch folder per test, the shipped configuration folder, and a port's message
// by CAN id.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "latctl/app/port_file.hpp"
#include "support/scratch.hpp"
#include "support/test_paths.hpp"

namespace latctl::apptest {

inline std::filesystem::path port_temp_dir(const std::string& name) {
  const std::filesystem::path d = latctl::test::process_scratch_dir("latctl_app_port") / name;
  std::filesystem::create_directories(d);
  return d;
}

inline std::filesystem::path config_dir() { return latctl::test::source_dir() / "firmware/config"; }

// The port's message with CAN id `id`, or nullptr.
inline const app::PortMessage* find_message(const app::Port& p, std::uint32_t id) {
  for (std::size_t i = 0; i < p.message_count; ++i) {
    if (p.messages[i].desc.id == id) return &p.messages[i];
  }
  return nullptr;
}

}  // namespace latctl::apptest
