// Firmware configuration: loading, gain-table selection and the configured cycle.
#include "latctl/app/fw_config.hpp"

#include <filesystem>
#include <fstream>
#include <ostream>
#include <type_traits>
#include <vector>

#include "latctl/builtin_gains/builtin_gains.hpp"
#include "latctl/config/controller_section.hpp"
#include "latctl/config/param_reader.hpp"
#include "latctl/core/gain_table_blob.hpp"

namespace latctl::app {

namespace fs = std::filesystem;
using config::ConfigError;
using config::TomlSection;

namespace {

std::string resolve(const std::string& base_file, const std::string& p) {
  const fs::path path(p);
  if (path.is_absolute()) return path.lexically_normal().string();
  return (fs::path(base_file).parent_path() / path).lexically_normal().string();
}

TomlSection section_of(const std::string& file, const toml::table& root, const char* name) {
  const toml::node* node = root.get(name);
  if (node != nullptr && !node->is_table()) {
    throw ConfigError(file + ": " + name + ": expected a table [" + name + "]");
  }
  return TomlSection(file, name, node != nullptr ? node->as_table() : nullptr);
}

// Field access for the declared [rx] and [rt] keys (latctl/params/rx.def, rt.def), in declaration order.
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc)                                   \
  static_assert(std::is_same_v<decltype(FwCycleParams{}.field), type>, "rx.def: type of " #key);      \
  static_assert(FwCycleParams{}.field == params::default_of<type>(params::kRx, #key), "default of " #key);
#include "latctl/params/rx.def"
#undef LATCTL_PARAM
constexpr params::Access<FwCycleParams> kRxAccess[] = {
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc)                      \
  {[](const FwCycleParams& p) { return static_cast<double>(p.field); },                  \
   [](FwCycleParams& p, double v) { p.field = params::from_si<type>(v); }},
#include "latctl/params/rx.def"
#undef LATCTL_PARAM
};
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc)                                   \
  static_assert(std::is_same_v<decltype(RtOptions{}.field), type>, "rt.def: type of " #key);      \
  static_assert(RtOptions{}.field == params::default_of<type>(params::kRt, #key), "default of " #key);
#include "latctl/params/rt.def"
#undef LATCTL_PARAM
constexpr params::Access<RtOptions> kRtAccess[] = {
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc)                      \
  {[](const RtOptions& o) { return static_cast<double>(o.field); },                      \
   [](RtOptions& o, double v) { o.field = params::from_si<type>(v); }},
#include "latctl/params/rt.def"
#undef LATCTL_PARAM
};

FwCycleParams parse_rx(const TomlSection& s) {
  FwCycleParams p;
  config::read_params<FwCycleParams>(s, params::kRx, kRxAccess, p);
  return p;
}

RtOptions parse_rt(const TomlSection& s) {
  RtOptions o;
  config::read_params<RtOptions>(s, params::kRt, kRtAccess, o);
  return o;
}

// [controller] lives in the vehicle file or in the firmware file, never both (no silent merging of two sets).
void load_controller_section(FwConfig& cfg, const toml::table& fw_root) {
  const bool in_fw = fw_root.get("controller") != nullptr;
  const bool in_vehicle = cfg.vehicle.root.get("controller") != nullptr;
  if (in_fw && in_vehicle) {
    throw ConfigError(cfg.path + ": [controller] is given here and in the vehicle file " + cfg.vehicle_path +
                      "; keep one of them");
  }
  if (in_fw) {
    cfg.controller = config::parse_controller_section(section_of(cfg.path, fw_root, "controller"));
    cfg.controller_source = cfg.path;
  } else {
    // load_vehicle_file already read and validated it (defaults when absent).
    cfg.controller = cfg.vehicle.controller;
    cfg.controller_source = in_vehicle ? cfg.vehicle_path : "defaults (no [controller] section)";
  }
}

}  // namespace

FwConfig load_fw_config(const std::string& path) {
  FwConfig cfg;
  cfg.path = path;
  const toml::table root = config::parse_toml_file(path);
  config::check_top_level(path, root, {"firmware", "rx", "rt", "controller"});

  const TomlSection fw = section_of(path, root, "firmware");
  if (!fw.present()) throw ConfigError(path + ": missing section [firmware] (it names at least the vehicle file)");
  const std::string vehicle = fw.string("vehicle");
  if (vehicle.empty()) fw.fail_value("vehicle", "must name the vehicle TOML file");
  cfg.vehicle_path = resolve(path, vehicle);
  if (const auto g = fw.optional_string("gain_table")) {
    if (g->empty()) fw.fail_value("gain_table", "must not be empty (leave the key out to use the built-in table)");
    cfg.gain_table_path = resolve(path, *g);
  }
  cfg.gain_table_required = fw.boolean_or("gain_table_required", false);
  if (cfg.gain_table_required && !cfg.gain_table_path) {
    fw.fail_value("gain_table_required", "is true but no gain_table is given");
  }
  cfg.bus = fw.string_or("bus", "");
  fw.finish();

  cfg.cycle = parse_rx(section_of(path, root, "rx"));
  cfg.rt = parse_rt(section_of(path, root, "rt"));

  // The vehicle file is validated by its own loader; a problem there names that file.
  cfg.vehicle = config::load_vehicle_file(cfg.vehicle_path);
  load_controller_section(cfg, root);
  return cfg;
}

GainSelection select_gain_table(const FwConfig& cfg, std::ostream& warnings) {
  GainSelection sel;
  sel.table = std::make_unique<core::GainTable>();
  const builtin_gains::Info& builtin = builtin_gains::info();
  const bool builtin_fits = cfg.vehicle.name == builtin.vehicle_name;

  std::string rejection;
  if (cfg.gain_table_path) {
    const std::string& file = *cfg.gain_table_path;
    std::ifstream in(file, std::ios::binary);
    if (!in) {
      rejection = file + ": cannot open";
    } else {
      const std::size_t limit = core::gain_blob_size(core::kGainTableCapacity);
      std::vector<char> bytes(limit + 1);
      in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      const auto n = static_cast<std::size_t>(in.gcount());
      if (in.bad()) {
        rejection = file + ": read error";
      } else if (n > limit) {
        rejection = file + ": larger than any gain table (" + std::to_string(limit) + " bytes at most)";
      } else {
        const core::BlobResult r = core::decode_gain_table(
            std::span<const std::byte>(reinterpret_cast<const std::byte*>(bytes.data()), n), *sel.table);
        if (r.ok()) {
          sel.source = GainSource::kOverride;
          char hash[24];
          std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(r.input_hash));
          sel.description = "gain table " + file + " (" + std::to_string(r.entries) + " entries, input hash " + hash + ")";
          return sel;
        }
        rejection = file + ": " + core::to_string(r.status);
        if (r.status == core::BlobStatus::non_finite || r.status == core::BlobStatus::not_monotonic) {
          rejection += " at entry " + std::to_string(r.entry);
        }
      }
    }
    if (cfg.gain_table_required) {
      throw ConfigError(cfg.path + ": firmware.gain_table: " + rejection + " (gain_table_required = true)");
    }
  }

  if (!builtin_fits) {
    throw ConfigError(cfg.path + ": the built-in gain table was generated for vehicle '" + builtin.vehicle_name +
                      "', not '" + cfg.vehicle.name + "' (" + cfg.vehicle_path + ")" +
                      (rejection.empty() ? std::string("; give firmware.gain_table = a table generated by `latctl gaingen` for it")
                                         : "; and the override was rejected: " + rejection));
  }
  const core::GainTable::Status s = builtin_gains::load(*sel.table);
  if (s != core::GainTable::Status::ok) {
    throw ConfigError(std::string("the built-in gain table is invalid: ") + core::to_string(s));
  }
  char hash[24];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(builtin.input_hash));
  sel.description = std::string("built-in gain table for '") + builtin.vehicle_name + "' (" +
                    std::to_string(builtin.entries) + " entries, input hash " + hash + ")";
  if (!rejection.empty()) {
    sel.source = GainSource::kBuiltinAfterRejectedOverride;
    warnings << "latctl-fw: warning: gain table override rejected: " << rejection << "; using the " << sel.description
             << "\n";
    sel.description += " after the override was rejected: " + rejection;
  }
  return sel;
}

ConfiguredCycle build_cycle(const FwConfig& cfg, std::ostream& warnings) {
  ConfiguredCycle out;
  out.gains = select_gain_table(cfg, warnings);
  out.cycle = std::make_unique<FwCycle>();
  const FwConfigureResult r = out.cycle->configure(cfg.vehicle.vehicle, cfg.controller, *out.gains.table, cfg.cycle);
  if (!r.ok()) {
    throw ConfigError(cfg.path + ": the firmware refused the configuration (vehicle " + cfg.vehicle_path +
                      ", [controller] from " + cfg.controller_source + "): " + describe(r));
  }
  return out;
}

}  // namespace latctl::app
