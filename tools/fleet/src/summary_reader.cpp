// Reading the per-trace summaries of corpus-replay folders.
#include "summary_reader.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "latctl/config/toml_section.hpp"
#include "latctl/fleet/fleet_replay.hpp"
#include "latctl/fleet/manifest.hpp"

namespace latctl::fleet::detail {

namespace fs = std::filesystem;
using config::ConfigError;

namespace {

constexpr const char* kSuffix = ".summary.json";

std::string key_path(const std::vector<std::string>& keys) {
  std::string s = "replay";
  for (const auto& k : keys) s += "." + k;
  return s;
}

const nlohmann::json* find(const TraceFiles& t, const std::vector<std::string>& keys) {
  const nlohmann::json* j = &t.summary;
  for (const std::string& k : std::vector<std::string>{"replay"}) {
    if (!j->is_object() || !j->contains(k)) return nullptr;
    j = &(*j)[k];
  }
  for (const std::string& k : keys) {
    if (!j->is_object() || !j->contains(k)) return nullptr;
    j = &(*j)[k];
  }
  return j;
}

}  // namespace

std::map<std::string, TraceFiles> read_summaries(const std::vector<std::string>& dirs) {
  if (dirs.empty()) throw ConfigError("no folder given");
  std::map<std::string, TraceFiles> out;
  for (const std::string& dir : dirs) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw ConfigError(dir + ": not a folder");
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if (name.size() > std::string(kSuffix).size() &&
          name.compare(name.size() - std::string(kSuffix).size(), std::string::npos, kSuffix) == 0) {
        files.push_back(e.path());
      }
    }
    if (ec) throw ConfigError(dir + ": cannot list: " + ec.message());
    if (files.empty()) {
      throw ConfigError(dir + ": holds no *" + std::string(kSuffix) + " (not a corpus-replay folder?)");
    }
    for (const fs::path& p : files) {
      TraceFiles t;
      t.dir = dir;
      t.summary_path = p.string();
      std::ifstream in(p);
      std::stringstream ss;
      ss << in.rdbuf();
      if (!in && !in.eof()) throw ConfigError(t.summary_path + ": cannot read");
      try {
        t.summary = nlohmann::json::parse(ss.str());
      } catch (const nlohmann::json::exception& e) {
        throw ConfigError(t.summary_path + ": not valid JSON: " + e.what());
      }
      if (!t.summary.is_object() || !t.summary.contains("id") || !t.summary["id"].is_string()) {
        throw ConfigError(t.summary_path + ": key \"id\": missing or not a string");
      }
      t.id = t.summary["id"].get<std::string>();
      const std::string expected = t.id + kSuffix;
      if (!valid_name(t.id) || p.filename().string() != expected) {
        throw ConfigError(t.summary_path + ": key \"id\": \"" + t.id + "\" does not match the file name");
      }
      if (!t.summary.contains("status") || !t.summary["status"].is_string() ||
          (t.summary["status"] != "ok" && t.summary["status"] != "failed")) {
        throw ConfigError(t.summary_path + ": key \"status\": missing or not \"ok\"/\"failed\"");
      }
      if (ok(t) && !(t.summary.contains("replay") && t.summary["replay"].is_object())) {
        throw ConfigError(t.summary_path + ": key \"replay\": missing or not an object in an \"ok\" summary");
      }
      const auto [it, fresh] = out.emplace(t.id, t);
      if (!fresh) {
        throw ConfigError(t.summary_path + ": trace \"" + t.id + "\" is also in " + it->second.summary_path +
                          " (the same trace in two folders)");
      }
    }
  }
  return out;
}

bool ok(const TraceFiles& t) { return t.summary["status"] == "ok"; }

bool has(const TraceFiles& t, const std::vector<std::string>& keys) { return find(t, keys) != nullptr; }

std::uint64_t count_at(const TraceFiles& t, const std::vector<std::string>& keys) {
  const nlohmann::json* j = find(t, keys);
  if (j == nullptr) return 0;
  if (!j->is_number_unsigned() && !(j->is_number_integer() && j->get<std::int64_t>() >= 0)) {
    throw ConfigError(t.summary_path + ": key \"" + key_path(keys) + "\": expected a count, got " + j->dump());
  }
  return j->get<std::uint64_t>();
}

double number_at(const TraceFiles& t, const std::vector<std::string>& keys) {
  const nlohmann::json* j = find(t, keys);
  if (j == nullptr) return 0.0;
  if (!j->is_number()) {
    throw ConfigError(t.summary_path + ": key \"" + key_path(keys) + "\": expected a number, got " + j->dump());
  }
  return j->get<double>();
}

}  // namespace latctl::fleet::detail
