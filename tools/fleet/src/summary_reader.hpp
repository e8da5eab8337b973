// Reading the per-trace summaries of corpus-replay folders (shared by the report and the diff).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace latctl::fleet::detail {

struct TraceFiles {
  std::string id;
  std::string dir;
  std::string summary_path;
  nlohmann::json summary;
};

// Every ID.summary.json of the folders, by id. Throws config::ConfigError as build_report documents.
[[nodiscard]] std::map<std::string, TraceFiles> read_summaries(const std::vector<std::string>& dirs);

// summary["replay"][key...] as an unsigned count; 0 when absent. Throws ConfigError naming the file and key for
// a value of another type.
[[nodiscard]] std::uint64_t count_at(const TraceFiles& t, const std::vector<std::string>& keys);
[[nodiscard]] double number_at(const TraceFiles& t, const std::vector<std::string>& keys);
[[nodiscard]] bool has(const TraceFiles& t, const std::vector<std::string>& keys);
[[nodiscard]] bool ok(const TraceFiles& t);

}  // namespace latctl::fleet::detail
