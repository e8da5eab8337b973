// `latctl faults --config FILE --out DIR [--spec docs/safety.md] [--class NAME ...] [--curve-radius R]`: the standing
// fault campaign (tools/faults, docs/safety.md "The fault campaign"). One run per fault class through the firmware's
// own cycle on a simulated clock; writes DIR/faults.csv and DIR/faults.md (each to a temporary file renamed on
// success). With
// --spec, every row is judged against the document's table and any miss is printed and exits 1.
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "latctl/app/fw_config.hpp"
#include "latctl/config/toml_section.hpp"
#include "latctl/faults/campaign.hpp"
#include "latctl/faults/spec.hpp"

namespace latctl::cli {

namespace {

struct FaultsCliOptions {
  std::string config;
  std::string out;
  std::string spec;
  std::vector<std::string> classes;
  faults::CampaignOptions campaign;
};

int run_faults_command(const FaultsCliOptions& o) {
  if (o.config.empty() || o.out.empty()) throw config::ConfigError("--config and --out are required");
  for (const std::string& c : o.classes) {
    bool known = false;
    for (const std::string& k : faults::fault_classes()) known = known || k == c;
    if (!known) throw config::ConfigError("--class \"" + c + "\": not a fault class (latctl faults --list)");
  }
  std::vector<faults::SpecRow> spec;
  if (!o.spec.empty()) spec = faults::parse_spec(o.spec);
  const app::FwConfig cfg = app::load_fw_config(o.config);
  app::ConfiguredCycle cc = app::build_cycle(cfg);
  std::vector<faults::FaultRow> rows;
  for (const std::string& c : o.classes.empty() ? faults::fault_classes() : o.classes) {
    rows.push_back(faults::run_fault(*cc.cycle, cfg, c, o.campaign));
  }
  faults::write_outputs(o.out, rows);
  std::size_t misses = 0;
  if (!spec.empty()) {
    for (const faults::FaultRow& r : rows) {
      const faults::SpecRow* s = nullptr;
      for (const faults::SpecRow& x : spec) {
        if (x.fault_class == r.fault_class) s = &x;
      }
      if (s == nullptr) {
        std::cerr << "latctl faults: " << r.fault_class << ": no row in " << o.spec << "\n";
        ++misses;
        continue;
      }
      for (const std::string& m : faults::check_row(*s, r)) {
        std::cerr << "latctl faults: " << o.spec << ":" << s->line << ": " << m << "\n";
        ++misses;
      }
    }
  }
  std::cout << "latctl faults: " << rows.size() << " classes, results in " << o.out << "/faults.csv and faults.md";
  if (!spec.empty()) std::cout << "; " << misses << " misses against " << o.spec;
  std::cout << "\n";
  return misses == 0 ? kExitOk : kExitFailure;
}

}  // namespace

void add_faults_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<FaultsCliOptions>();
  auto* cmd = app.add_subcommand("faults", "the fault campaign: every fault class through the firmware cycle");
  cmd->add_option("--config", o->config, "firmware configuration TOML (as latctl-fw --config)");
  cmd->add_option("--out", o->out, "directory for faults.csv and faults.md");
  cmd->add_option("--spec", o->spec, "judge the rows against this document's fault-campaign table (exit 1 on a miss)");
  cmd->add_option("--class", o->classes, "run only these classes (repeatable)");
  cmd->add_option("--curve-radius", o->campaign.curve_radius_m,
                  "the road: 0 straight, R > 0 a left curve of radius R m, R < 0 a right one")
      ->capture_default_str()
      ->check([](const std::string& text) {
        const double v = std::strtod(text.c_str(), nullptr);
        return std::isfinite(v) && (v == 0.0 || std::fabs(v) >= 50.0)
                   ? std::string()
                   : std::string("must be 0 or a radius of at least 50 m, got " + text);
      });
  cmd->add_flag_callback(
      "--list",
      [] {
        for (const std::string& c : faults::fault_classes()) std::cout << c << "\n";
        throw CLI::Success();
      },
      "print the fault classes and exit");
  cmd->callback([&ctx, o] { run_guarded(ctx, "faults", [&] { return run_faults_command(*o); }); });
}

}  // namespace latctl::cli
