// `latctl dbc`: DBC tools on the project's own parser and codec engine.
//   info FILE [--verbose] [--strict]                counts (and a listing) of what the file defines
//   codegen --dbc FILE --out HEADER [--node N] ...  the constexpr tables + typed wrappers (bootstrap: CMake runs it)
//   decode --dbc [IFACE=]FILE... --log LOG [--signals M.S,...] [--interface IF] [--labels] [--strict] --csv OUT
//                                                   candump log -> t,message,signal,value
// Warnings name file:line; --strict refuses a DBC that draws any. Any bad DBC, log line or argument ends with a
// message naming the file/line/item and exit code 2.
#include <array>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "latctl/config/file_checks.hpp"
#include "latctl/config/printable.hpp"
#include "latctl/config/staged_files.hpp"
#include "latctl/dbc/codegen.hpp"
#include "latctl/dbc/database.hpp"
#include "latctl/dbc/frame_decoder.hpp"
#include "latctl/dbc/parser.hpp"
#include "latctl/dbc/text.hpp"
#include "latctl/hash/fnv1a64.hpp"
#ifndef LATCTL_BOOTSTRAP
#include "latctl/hal/candump.hpp"
#endif

namespace latctl::cli {

namespace {

std::string shortest(double v) {
  std::array<char, 64> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return {buf.data(), r.ptr};
}

std::string hex_id(std::uint32_t id, bool extended) {
  std::array<char, 16> buf{};
  std::snprintf(buf.data(), buf.size(), extended ? "0x%08X" : "0x%03X", id);
  return buf.data();
}

// A DBC string as UTF-8 with its control characters escaped (\x1b): it goes to a terminal or a CSV report.
std::string shown(std::string_view dbc_text) { return config::printable(dbc::to_utf8(dbc_text)); }

void print_warnings(const dbc::Database& db) {
  for (const auto& w : db.warnings) {
    std::cerr << db.file;
    if (w.line != 0) std::cerr << ":" << w.line << ":" << w.column;
    std::cerr << ": warning: " << shown(w.message) << "\n";
  }
}

// ---- info ------------------------------------------------------------------------------------------------

struct InfoOptions {
  std::string file;
  bool verbose = false;
  bool strict = false;
};

void list_signal(const dbc::Signal& s) {
  const auto& l = s.desc.layout;
  std::cout << "    SG_ " << shown(s.name);
  if (s.is_multiplexer && !s.mux_value) std::cout << " M";
  if (s.mux_value) std::cout << " m" << *s.mux_value << (s.is_multiplexer ? "M" : "");
  std::cout << " : " << l.start_bit << "|" << static_cast<unsigned>(l.length) << "@"
            << (l.order == dbc::ByteOrder::kIntel ? "1" : "0") << (l.is_signed ? "-" : "+") << " ("
            << shortest(s.desc.factor) << "," << shortest(s.desc.offset) << ") [" << shortest(s.desc.minimum) << "|"
            << shortest(s.desc.maximum) << "] \"" << shown(s.unit) << "\"";
  if (l.value_type == dbc::ValueType::kFloat32) std::cout << " float";
  if (l.value_type == dbc::ValueType::kFloat64) std::cout << " double";
  if (!s.values.empty()) std::cout << " {" << s.values.size() << " values}";
  std::cout << "\n";
}

int run_info(const InfoOptions& o) {
  config::refuse_directory("FILE", o.file);
  const dbc::Database db = dbc::load_dbc_file(o.file, dbc::ParseOptions{o.strict});
  print_warnings(db);
  std::size_t fd = 0, ext = 0, muxed_msgs = 0, cyc = 0, e2e = 0;
  std::size_t intel = 0, motorola = 0, sgn = 0, f32 = 0, f64 = 0, mux_sig = 0, with_values = 0;
  for (const auto& m : db.messages) {
    fd += m.is_fd() ? 1U : 0U;
    ext += m.extended ? 1U : 0U;
    muxed_msgs += m.is_multiplexed() ? 1U : 0U;
    cyc += (m.cycle_time_ms && *m.cycle_time_ms > 0) ? 1U : 0U;
    e2e += m.e2e.profile != dbc::E2EProfile::kNone ? 1U : 0U;
    for (const auto& s : m.signals) {
      (s.desc.layout.order == dbc::ByteOrder::kIntel ? intel : motorola) += 1;
      sgn += s.desc.layout.is_signed ? 1U : 0U;
      f32 += s.desc.layout.value_type == dbc::ValueType::kFloat32 ? 1U : 0U;
      f64 += s.desc.layout.value_type == dbc::ValueType::kFloat64 ? 1U : 0U;
      mux_sig += (s.is_multiplexer || s.mux_value) ? 1U : 0U;
      with_values += s.values.empty() ? 0U : 1U;
    }
  }
  std::cout << "file: " << db.file << "\n"
            << "nodes: " << db.nodes.size() << "\n"
            << "messages: " << db.messages.size() << " (extended " << ext << ", CAN FD " << fd << ", multiplexed "
            << muxed_msgs << ", with cycle time " << cyc << ", E2E protected " << e2e << ")\n"
            << "signals: " << db.signal_count() << " (Intel " << intel << ", Motorola " << motorola << ", signed "
            << sgn << ", float " << f32 << ", double " << f64 << ", multiplexing " << mux_sig << ", with VAL_ "
            << with_values << ")\n"
            << "value tables: " << db.value_tables.size() << "\n"
            << "attribute definitions: " << db.attribute_definitions.size() << "\n"
            << "warnings: " << db.warnings.size() << "\n";
  if (!o.verbose) return kExitOk;
  for (const auto& m : db.messages) {
    std::cout << "  BO_ " << hex_id(m.id, m.extended) << " " << shown(m.name) << " " << static_cast<unsigned>(m.length)
              << " bytes";
    if (m.cycle_time_ms) std::cout << ", " << *m.cycle_time_ms << " ms";
    if (!m.transmitter.empty()) std::cout << ", from " << shown(m.transmitter);
    if (m.e2e.profile != dbc::E2EProfile::kNone) std::cout << ", E2E";
    std::cout << "\n";
    for (const auto& s : m.signals) list_signal(s);
  }
  return kExitOk;
}

// ---- codegen ---------------------------------------------------------------------------------------------

struct CodegenCliOptions {
  std::string dbc;
  std::string out;
  std::string cpp_namespace = "latctl::dbc::generated";
  std::string node = "LATCTL";
  bool strict = false;
};

int run_codegen(const CodegenCliOptions& o) {
  config::refuse_directory("--dbc", o.dbc);
  std::ifstream in(o.dbc, std::ios::binary);
  if (!in) throw std::runtime_error(o.dbc + ": cannot open for reading");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string bytes = text.str();
  const dbc::Database db = dbc::parse_dbc(bytes, o.dbc, dbc::ParseOptions{o.strict});
  print_warnings(db);
  dbc::CodegenOptions opt;
  opt.cpp_namespace = o.cpp_namespace;
  opt.node = o.node;
  opt.source_name = std::filesystem::path(o.dbc).filename().string();
  opt.source_hash = hash::fnv1a64(bytes);
  const std::string header = dbc::generate_cpp_header(db, opt);
  // Rewritten only on change, so an unchanged DBC does not rebuild everything that includes the header.
  const std::filesystem::path out(o.out);
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  config::write_file_atomically(o.out, header, true, "--out");
  return kExitOk;
}

#ifndef LATCTL_BOOTSTRAP
// ---- decode ----------------------------------------------------------------------------------------------

struct DecodeOptions {
  std::vector<std::string> dbcs;  // FILE (every interface) or IFACE=FILE (frames of that interface only)
  std::string log;
  std::vector<std::string> signals;
  std::string csv;
  std::string interface_name;  // empty: every interface
  bool labels = false;         // value-table label instead of the number where the raw value has one
  bool strict = false;
};

std::string timestamp_text(std::int64_t ns) {
  const bool neg = ns < 0;
  const std::uint64_t a = neg ? static_cast<std::uint64_t>(-(ns + 1)) + 1U : static_cast<std::uint64_t>(ns);
  const std::uint64_t sec = a / 1000000000U;
  const std::uint64_t frac = a % 1000000000U;
  std::array<char, 48> buf{};
  if (frac % 1000U == 0) {
    std::snprintf(buf.data(), buf.size(), "%s%llu.%06llu", neg ? "-" : "", static_cast<unsigned long long>(sec),
                  static_cast<unsigned long long>(frac / 1000U));
  } else {
    std::snprintf(buf.data(), buf.size(), "%s%llu.%09llu", neg ? "-" : "", static_cast<unsigned long long>(sec),
                  static_cast<unsigned long long>(frac));
  }
  return buf.data();
}

// CSV field: quoted when it holds a comma, quote or line break (DBC names never do, labels could).
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// The DBCs of one decode run and which frames each one speaks for. A file given as IFACE=FILE decodes only the
// frames of that interface (a log of several buses whose ids overlap, as the RAV4 log's can0 and can1 do); a
// plain FILE decodes every interface. Two files that can see the same frame may not define the same id.
class DbcSet {
 public:
  DbcSet(const std::vector<std::string>& specs, bool strict) {
    for (const auto& spec : specs) {
      Entry e;
      const auto eq = spec.find('=');
      if (eq != std::string::npos && is_interface_name(spec.substr(0, eq))) {
        e.interface_name = spec.substr(0, eq);
        e.path = spec.substr(eq + 1);
      } else {
        e.path = spec;
      }
      if (e.path.empty()) throw std::runtime_error("--dbc '" + spec + "': no file");
      e.db = dbc::load_dbc_file(e.path, dbc::ParseOptions{strict});
      print_warnings(e.db);
      entries_.push_back(std::move(e));
    }
    for (std::size_t i = 0; i < entries_.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) check_clash(entries_[j], entries_[i]);
    }
  }

  // The message for a frame seen on `interface_name`, nullptr when no file defines it there.
  [[nodiscard]] const dbc::Message* find(const std::string& interface_name, std::uint32_t id, bool extended) const {
    for (const auto& e : entries_) {
      if (!e.interface_name.empty() && e.interface_name != interface_name) continue;
      if (const dbc::Message* m = e.db.find_message(id, extended)) return m;
    }
    return nullptr;
  }

  // A message by name across the files; two files defining the name is an error (the item would be ambiguous).
  [[nodiscard]] const dbc::Message* find(const std::string& name, const std::string& item) const {
    const dbc::Message* found = nullptr;
    const std::string* found_in = nullptr;
    for (const auto& e : entries_) {
      const dbc::Message* m = e.db.find_message(name);
      if (!m) continue;
      if (found) {
        throw std::runtime_error("--signals item '" + item + "': message '" + name + "' is defined in " + *found_in +
                                 " and in " + e.path);
      }
      found = m;
      found_in = &e.path;
    }
    return found;
  }

  [[nodiscard]] std::string files() const {
    std::string out;
    for (const auto& e : entries_) out += (out.empty() ? "" : ", ") + e.path;
    return out;
  }

  template <typename Fn>
  void for_each_message(Fn&& fn) const {
    for (const auto& e : entries_) {
      for (const auto& m : e.db.messages) fn(m);
    }
  }

 private:
  struct Entry {
    std::string interface_name;  // empty: every interface
    std::string path;
    dbc::Database db;
  };

  // The IFACE of IFACE=FILE: 1..15 of [A-Za-z0-9_.-] (can0, vcan1, can_pt). Narrower than what Linux allows in a
  // name on purpose, so that a path is never taken for a binding: `./a=b.dbc` always names a file.
  static bool is_interface_name(const std::string& s) {
    if (s.empty() || s.size() > 15) return false;
    for (const char c : s) {
      const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                      c == '-' || c == '.';
      if (!ok) return false;
    }
    return s != "." && s != "..";
  }

  static void check_clash(const Entry& a, const Entry& b) {
    if (!a.interface_name.empty() && !b.interface_name.empty() && a.interface_name != b.interface_name) return;
    for (const auto& m : b.db.messages) {
      const dbc::Message* other = a.db.find_message(m.id, m.extended);
      if (!other) continue;
      throw std::runtime_error("--dbc: id " + hex_id(m.id, m.extended) + " is message '" + shown(other->name) +
                               "' in " + a.path + " (line " + std::to_string(other->line) + ") and '" + shown(m.name) +
                               "' in " + b.path + " (line " + std::to_string(m.line) +
                               "); give each file for its own bus as IFACE=FILE");
    }
  }

  std::vector<Entry> entries_;
};

// The value-table label of the signal's raw value in this payload, nullptr when it has none.
const std::string* label_of(const dbc::Signal& s, std::span<const std::uint8_t> payload) {
  const dbc::SignalLayout& l = s.desc.layout;
  if (s.values.empty() || l.value_type != dbc::ValueType::kInteger) return nullptr;
  const double raw = dbc::raw_to_number(l, dbc::extract_bits(l, payload));
  for (const auto& v : s.values) {
    if (static_cast<double>(v.value) == raw) return &v.label;
  }
  return nullptr;
}

int run_decode(const DecodeOptions& o) {
  for (const auto& f : o.dbcs)
    config::refuse_directory("--dbc", f.find('=') == std::string::npos ? f : f.substr(f.find('=') + 1));
  config::refuse_directory("--log", o.log);
  const DbcSet dbcs(o.dbcs, o.strict);
  // --signals MSG.SIG,...: every item must name a real signal.
  std::set<std::pair<const dbc::Message*, std::size_t>> wanted;
  for (const auto& item : o.signals) {
    const auto dot = item.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == item.size()) {
      throw std::runtime_error("--signals item '" + item + "' is not MESSAGE.SIGNAL");
    }
    const dbc::Message* m = dbcs.find(item.substr(0, dot), item);
    if (!m) {
      throw std::runtime_error("--signals item '" + item + "': no message '" + item.substr(0, dot) + "' in " +
                               dbcs.files());
    }
    const dbc::Signal* s = m->find_signal(item.substr(dot + 1));
    if (!s)
      throw std::runtime_error("--signals item '" + item + "': message " + m->name + " has no signal '" +
                               item.substr(dot + 1) + "'");
    wanted.emplace(m, static_cast<std::size_t>(s - m->signals.data()));
  }
  std::vector<config::NamedPath> inputs{{"--log", o.log}};
  for (const auto& f : o.dbcs) {
    inputs.push_back({"--dbc", f.find('=') == std::string::npos ? f : f.substr(f.find('=') + 1)});
  }
  config::refuse_same_files(inputs, {{"--csv", o.csv}});
  // Staged: a bad log line part-way leaves --csv as it was, not a valid-looking CSV of the frames before it.
  config::StagedFiles staged;
  std::ofstream file;
  std::ostream* out = &std::cout;
  if (o.csv != "-") {
    const std::string tmp = staged.stage(o.csv, "--csv");
    file.open(tmp, std::ios::binary | std::ios::trunc);
    if (!file) throw std::runtime_error(o.csv + ": cannot open for writing");
    out = &file;
  }
  *out << "t,message,signal,value\n";

  std::size_t max_signals = 0;
  std::map<const dbc::Message*, std::pair<std::string, std::vector<std::string>>> names;  // UTF-8, CSV-ready
  dbcs.for_each_message([&](const dbc::Message& m) {
    max_signals = std::max(max_signals, m.signals.size());
    auto& n = names[&m];
    n.first = csv_field(shown(m.name));
    for (const auto& s : m.signals) n.second.push_back(csv_field(shown(s.name)));
  });
  std::vector<dbc::SignalValue> values(max_signals);

  std::size_t frames = 0, decoded = 0, unknown = 0, skipped_kind = 0, length_mismatch = 0, rows = 0, other_if = 0;
  std::size_t truncated = 0, out_of_range = 0, not_finite = 0, labelled = 0;
  hal::candump::LogReader reader(o.log);
  hal::candump::LogRecord rec;
  while (reader.next(rec)) {
    ++frames;
    // A log may hold several buses whose ids overlap (the RAV4 trace: radar 0x228/0x230 on can1).
    if (!o.interface_name.empty() && rec.interface_name != o.interface_name) {
      ++other_if;
      continue;
    }
    const hal::CanFrame& f = rec.frame;
    if (f.error || f.remote) {
      ++skipped_kind;
      continue;
    }
    const dbc::Message* m = dbcs.find(std::string(rec.interface_name), f.id, f.extended);
    if (!m) {
      ++unknown;
      continue;
    }
    ++decoded;
    if (f.len != m->length) ++length_mismatch;
    const std::span<const std::uint8_t> payload(f.data.data(), f.len);
    const std::size_t n = dbc::decode_message(*m, payload, values);
    const auto& nm = names[m];
    std::string t;
    for (std::size_t i = 0; i < n; ++i) {
      const auto& v = values[i];
      if (!wanted.empty() && wanted.count({m, v.signal_index}) == 0) continue;
      if (v.result.status == dbc::DecodeStatus::kTruncated || v.result.status == dbc::DecodeStatus::kBadLayout) {
        ++truncated;
        continue;
      }
      out_of_range += v.result.status == dbc::DecodeStatus::kOutOfRange ? 1U : 0U;
      not_finite += v.result.status == dbc::DecodeStatus::kNotFinite ? 1U : 0U;
      if (t.empty()) t = timestamp_text(f.timestamp_ns);
      *out << t << ',' << nm.first << ',' << nm.second[v.signal_index] << ',';
      const std::string* label = o.labels ? label_of(m->signals[v.signal_index], payload) : nullptr;
      if (label) {
        *out << csv_field(shown(*label)) << '\n';
        ++labelled;
      } else {
        *out << shortest(v.result.value) << '\n';
      }
      ++rows;
    }
  }
  out->flush();
  if (!*out) throw std::runtime_error(o.csv + ": write failed");
  if (file.is_open()) {
    file.close();
    if (!file) throw std::runtime_error(o.csv + ": write failed");
  }
  staged.commit();
  std::cerr << "latctl dbc decode: " << frames << " frames, " << other_if << " on other interfaces, " << decoded
            << " decoded, " << unknown << " with ids not in the DBC, " << skipped_kind << " remote/error, "
            << length_mismatch << " with a length other than the DBC's; " << rows << " rows, " << truncated
            << " signals past the frame's end, " << out_of_range << " values outside [min|max], " << not_finite
            << " not finite";
  if (o.labels) std::cerr << ", " << labelled << " as labels";
  std::cerr << "\n";
  return kExitOk;
}
#endif

}  // namespace

void add_dbc_command(CLI::App& app, CommandContext& ctx) {
  auto* dbc_cmd = app.add_subcommand("dbc", "DBC files: summary, code generation, decoding candump logs");
  dbc_cmd->require_subcommand(1);

  auto info = std::make_shared<InfoOptions>();
  auto* info_cmd = dbc_cmd->add_subcommand("info", "counts of messages and signals (a listing with --verbose)");
  info_cmd->add_option("FILE", info->file, "DBC file")->required();
  info_cmd->add_flag("--verbose,-v", info->verbose, "list every message and signal");
  info_cmd->add_flag("--strict", info->strict, "refuse a file that draws any warning");
  info_cmd->callback([&ctx, info] { run_guarded(ctx, "dbc info", [&] { return run_info(*info); }); });

  auto gen = std::make_shared<CodegenCliOptions>();
  auto* gen_cmd = dbc_cmd->add_subcommand("codegen", "generate constexpr descriptor tables and typed wrappers");
  gen_cmd->add_option("--dbc", gen->dbc, "DBC file")->required();
  gen_cmd->add_option("--out", gen->out, "header to write")->required();
  gen_cmd->add_option("--namespace", gen->cpp_namespace, "C++ namespace of the generated code")->capture_default_str();
  gen_cmd->add_option("--node", gen->node, "node whose TX/RX sets are listed")->capture_default_str();
  gen_cmd->add_flag("--strict", gen->strict, "refuse a file that draws any warning");
  gen_cmd->callback([&ctx, gen] { run_guarded(ctx, "dbc codegen", [&] { return run_codegen(*gen); }); });

#ifndef LATCTL_BOOTSTRAP
  auto dec = std::make_shared<DecodeOptions>();
  auto* dec_cmd = dbc_cmd->add_subcommand("decode", "decode a candump log into CSV rows t,message,signal,value");
  dec_cmd
      ->add_option("--dbc", dec->dbcs,
                   "DBC file (repeatable; ids are resolved across the files and a clash is an error); "
                   "IFACE=FILE decodes only that interface's frames with it")
      ->required();
  dec_cmd->add_option("--log", dec->log, "candump -l log ('-' = stdin)")->required();
  dec_cmd->add_option("--signals", dec->signals, "only these MESSAGE.SIGNAL items")->delimiter(',');
  dec_cmd->add_option("--csv", dec->csv, "CSV output ('-' = stdout)")->required();
  dec_cmd->add_option("--interface", dec->interface_name, "only frames from this interface (e.g. can0)");
  dec_cmd->add_flag("--labels", dec->labels, "print a value's VAL_ label instead of the number where it has one");
  dec_cmd->add_flag("--strict", dec->strict, "refuse a DBC that draws any warning");
  dec_cmd->callback([&ctx, dec] { run_guarded(ctx, "dbc decode", [&] { return run_decode(*dec); }); });
#endif
}

}  // namespace latctl::cli
