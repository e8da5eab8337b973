// `latctl`: the offline tool suite (gain tables, DBC tools, replay, simulation, HIL plant).
#include <iostream>
#include <string>

#include "commands.hpp"
#ifndef LATCTL_BOOTSTRAP
#include "latctl/version.hpp"
#endif

int main(int argc, char** argv) {
  CLI::App app{"latctl: lane-keeping lateral controller tools", "latctl"};
  app.require_subcommand(1);
#ifndef LATCTL_BOOTSTRAP
  app.set_version_flag("--version", std::string("latctl ") + latctl::version::kText);
#else
  // The build-time generator: no commit stamp, so that a new commit does not rerun the code generation.
  app.set_version_flag("--version", "latctl-bootstrap " LATCTL_PROJECT_VERSION);
#endif
  latctl::cli::CommandContext ctx;
  // Bootstrap commands (see commands.hpp):
  latctl::cli::add_gaingen_command(app, ctx);
  latctl::cli::add_gains_command(app, ctx);
  latctl::cli::add_dbc_command(app, ctx);
  latctl::cli::add_params_command(app, ctx);

#ifndef LATCTL_BOOTSTRAP
  // Full set:
  latctl::cli::add_replay_command(app, ctx);
  latctl::cli::add_replay_report_command(app, ctx);
  latctl::cli::add_replay_diff_command(app, ctx);
  latctl::cli::add_sim_command(app, ctx);
  latctl::cli::add_plant_command(app, ctx);
  latctl::cli::add_faults_command(app, ctx);
  latctl::cli::add_port_command(app, ctx);

#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return latctl::cli::kExitUsage;
  }
  return ctx.exit_code;
}
