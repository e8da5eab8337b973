// The corpus manifest reader and the shard selection.
#include "latctl/fleet/manifest.hpp"

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "latctl/config/toml_section.hpp"

namespace latctl::fleet {

namespace fs = std::filesystem;
using config::ConfigError;

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream ss(s);
  while (std::getline(ss, item, sep)) out.push_back(trim(item));
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

std::string shown(const std::string& s) {
  std::string q = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      q += buf;
    } else {
      q += c;
    }
  }
  return q + "\"";
}

std::string resolve(const fs::path& base, const std::string& p) {
  const fs::path path(p);
  return (path.is_absolute() ? path : base / path).lexically_normal().string();
}

}  // namespace

bool valid_name(const std::string& s) noexcept {
  if (s.empty() || s.size() > 128 || s[0] == '.') return false;
  for (const char c : s) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

Manifest read_manifest(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw ConfigError(path + ": is a directory, not a manifest file");
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the manifest");
  Manifest m;
  m.path = path;
  const fs::path base = fs::path(path).parent_path();
  const std::vector<std::string> known = {"id", "trace", "config", "interface", "tags"};
  std::map<std::string, std::size_t> column;  // name -> index
  std::size_t n_columns = 0;
  std::map<std::string, std::size_t> id_line;
  std::string text;
  std::size_t line = 0;
  const auto where = [&] { return path + ":" + std::to_string(line) + ": "; };
  while (std::getline(in, text)) {
    ++line;
    if (text.size() > 65536) throw ConfigError(where() + "line longer than 65536 characters");
    const std::string t = trim(text);
    if (t.empty() || t[0] == '#') continue;
    const std::vector<std::string> fields = split(t, ',');
    if (n_columns == 0) {  // the header
      for (std::size_t i = 0; i < fields.size(); ++i) {
        const std::string& name = fields[i];
        bool ok = false;
        for (const auto& k : known) ok = ok || k == name;
        if (!ok) {
          throw ConfigError(where() + "unknown column " + shown(name) +
                            " in the header (known: id, trace, config, interface, tags)");
        }
        if (!column.emplace(name, i).second) throw ConfigError(where() + "column " + shown(name) + " twice");
      }
      for (const char* req : {"trace", "config"}) {
        if (column.count(req) == 0) {
          throw ConfigError(where() + "the header lacks the required column \"" + req + "\" (got " + shown(t) + ")");
        }
      }
      n_columns = fields.size();
      continue;
    }
    if (fields.size() != n_columns) {
      throw ConfigError(where() + std::to_string(fields.size()) + " fields, the header has " +
                        std::to_string(n_columns) + " (a field cannot contain a comma)");
    }
    const auto get = [&](const char* name) -> std::string {
      const auto it = column.find(name);
      return it == column.end() ? std::string() : fields[it->second];
    };
    ManifestEntry e;
    e.line = line;
    e.trace = get("trace");
    e.config = get("config");
    if (e.trace.empty()) throw ConfigError(where() + "column \"trace\": empty");
    if (e.config.empty()) throw ConfigError(where() + "column \"config\": empty");
    e.id = get("id");
    if (e.id.empty()) {
      e.id = fs::path(e.trace).filename().string();
      if (e.id.size() > 4 && e.id.compare(e.id.size() - 4, 4, ".log") == 0) e.id.resize(e.id.size() - 4);
    }
    if (!valid_name(e.id)) {
      throw ConfigError(where() + "column \"id\": " + shown(e.id) +
                        " is not a valid id (1..128 of A-Z a-z 0-9 . _ -, not starting with '.')");
    }
    e.interface = get("interface");
    const std::string tags = get("tags");
    if (!tags.empty()) {
      for (const std::string& tag : split(tags, ';')) {
        if (!valid_name(tag)) {
          throw ConfigError(where() + "column \"tags\": " + shown(tag) +
                            " is not a valid tag (1..128 of A-Z a-z 0-9 . _ -, not starting with '.')");
        }
        e.tags.push_back(tag);
      }
    }
    const auto [it, fresh] = id_line.emplace(e.id, line);
    if (!fresh) {
      throw ConfigError(where() + "column \"id\": " + shown(e.id) + " already used on line " +
                        std::to_string(it->second));
    }
    e.trace_path = resolve(base, e.trace);
    e.config_path = resolve(base, e.config);
    m.entries.push_back(std::move(e));
  }
  if (in.bad()) throw ConfigError(path + ": read error");
  if (n_columns == 0) throw ConfigError(path + ": no header line (e.g. \"id,trace,config,tags\")");
  if (m.entries.empty()) throw ConfigError(path + ": lists no trace");
  return m;
}

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  const auto bad = [&](const std::string& why) {
    return ConfigError("--shard " + shown(text) + ": " + why + " (expected I/K with 0 <= I < K, e.g. 0/4)");
  };
  if (slash == std::string::npos) throw bad("no '/'");
  const auto number = [&](std::string_view s) {
    std::size_t v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc{} || end != s.data() + s.size()) throw bad("not an unsigned integer");
    return v;
  };
  const std::string_view all(text);
  Shard s{number(all.substr(0, slash)), number(all.substr(slash + 1))};
  if (s.count == 0) throw bad("K must be >= 1");
  if (s.index >= s.count) throw bad("I must be < K");
  return s;
}

std::vector<ManifestEntry> select_shard(const Manifest& m, Shard s) {
  std::vector<ManifestEntry> out;
  for (std::size_t i = s.index; i < m.entries.size(); i += s.count) out.push_back(m.entries[i]);
  return out;
}

}  // namespace latctl::fleet
