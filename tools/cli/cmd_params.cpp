// `latctl params`: what the parameter declarations (firmware/params/include/latctl/params/*.def) produce besides
// code: params.json for scripts (the build writes build/share/latctl/params.json with it), the Markdown table of a
// section, and the tables in docs/ (checked against the declaration by a ctest, rewritten with --update-docs).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "latctl/config/param_docs.hpp"
#include "latctl/config/staged_files.hpp"
#include "latctl/config/toml_section.hpp"

namespace latctl::cli {

namespace {

namespace fs = std::filesystem;

struct Options {
  std::string json;
  std::string markdown;
  std::vector<std::string> check_docs;
  std::vector<std::string> update_docs;
};

std::string read_text(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw config::ConfigError(path + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw config::ConfigError(path + ": cannot open");
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) throw config::ConfigError(path + ": read error");
  return os.str();
}

// Through config::StagedFiles (a failed write leaves the old file); with `keep_unchanged`, a file that already holds
// `text` is left alone (a docs file keeps its time stamp).
void write_text(const std::string& path, const std::string& text, bool keep_unchanged) {
  const fs::path out(path);
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  config::write_file_atomically(path, text, keep_unchanged);
}

int run(const Options& o) {
  const int actions = (o.json.empty() ? 0 : 1) + (o.markdown.empty() ? 0 : 1) + (o.check_docs.empty() ? 0 : 1) +
                      (o.update_docs.empty() ? 0 : 1);
  if (actions != 1) throw config::ConfigError("give exactly one of --json, --markdown, --check-docs, --update-docs");
  if (!o.json.empty()) {
    write_text(o.json, config::params_json(), false);
    return kExitOk;
  }
  if (!o.markdown.empty()) {
    for (const config::NamedSection& s : config::declared_sections()) {
      if (o.markdown == s.name) {
        std::cout << config::markdown_table(s);
        return kExitOk;
      }
    }
    std::string names;
    for (const config::NamedSection& s : config::declared_sections())
      names += std::string(names.empty() ? "" : ", ") + s.name;
    throw config::ConfigError("--markdown " + o.markdown + ": no such section (declared: " + names + ")");
  }
  int status = kExitOk;
  for (const std::string& file : o.check_docs.empty() ? o.update_docs : o.check_docs) {
    const std::string text = read_text(file);
    const config::DocBlocks r = config::regenerate_doc_blocks(text, file);
    if (r.blocks == 0) throw config::ConfigError(file + ": no '<!-- BEGIN params:SECTION ... -->' block");
    if (!o.update_docs.empty()) {
      write_text(file, r.text, true);
    } else if (!r.first_stale.empty()) {
      std::cerr << "latctl params: " << file << ": the table of [" << r.first_stale
                << "] differs from its declaration (latctl/params); run `latctl params --update-docs " << file << "`\n";
      status = kExitFailure;
    }
  }
  return status;
}

}  // namespace

void add_params_command(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand(
      "params", "Parameter declarations: write params.json, print a section's table, check or update the docs tables");
  auto o = std::make_shared<Options>();
  cmd->add_option("--json", o->json, "Write every declared parameter to this JSON file (for scripts)");
  cmd->add_option("--markdown", o->markdown, "Print the Markdown table of one section (controller, rx, rt, vehicle)");
  cmd->add_option("--check-docs", o->check_docs, "Exit 1 if a params table in these Markdown files is stale");
  cmd->add_option("--update-docs", o->update_docs, "Rewrite the params tables in these Markdown files");
  cmd->callback([o, &ctx] { run_guarded(ctx, "params", [&] { return run(*o); }); });
}

}  // namespace latctl::cli
