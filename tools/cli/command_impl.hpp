#pragma once

#include <exception>
#include <iostream>

#include "latctl/config/printable.hpp"

namespace latctl::cli {

template <typename F>
void run_guarded(CommandContext& ctx, const char* command, F&& body) {
  try {
    ctx.exit_code = body();
  } catch (const std::exception& e) {
    // Messages quote file text (names, values): its control characters are escaped, never sent to the terminal.
    std::cerr << "latctl " << command << ": " << config::printable(e.what(), true) << "\n";
    ctx.exit_code = kExitUsage;
  }
}

}  // namespace latctl::cli
