// Port file loading: TOML + DBC -> app::Port, every mapped item checked against the DBC.
#include "latctl/app/port_file.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "latctl/config/file_checks.hpp"
#include "latctl/config/toml_section.hpp"
#include "latctl/dbc/database.hpp"
#include "latctl/dbc/e2e.hpp"
#include "latctl/dbc/parser.hpp"

namespace latctl::app {

namespace fs = std::filesystem;
using config::ConfigError;
using config::TomlSection;

namespace {

// The Mobileye-layout lane frames are latctl.dbc's; a port places them on one of its buses.
struct LaneMessage {
  const char* name;
  LaneRole role;
};

std::string find_dbc(const std::string& port_path, const std::string& dbc) {
  const fs::path p(dbc);
  if (p.is_absolute()) return p.string();
  std::vector<fs::path> dirs{fs::path(port_path).parent_path()};
  if (const char* env = std::getenv("LATCTL_DBC_PATH"); env != nullptr) {
    std::stringstream list(env);
    std::string dir;
    while (std::getline(list, dir, ':')) {
      if (!dir.empty()) dirs.emplace_back(dir);
    }
  }
  std::string searched;
  for (const fs::path& d : dirs) {
    const fs::path candidate = d / p;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) return candidate.lexically_normal().string();
    searched += (searched.empty() ? "" : ", ") + (d.empty() ? std::string(".") : d.string());
  }
  throw ConfigError(port_path + ": [port] dbc = \"" + dbc + "\": not found in " + searched +
                    " (the port file's folder, then each folder of LATCTL_DBC_PATH)");
}

std::vector<std::string> string_list(const TomlSection& s, std::string_view key, bool required) {
  const toml::node* n = s.node(key);
  if (n == nullptr) {
    if (required) s.fail_missing(key);
    return {};
  }
  std::vector<std::string> out;
  const toml::array* a = n->as_array();
  if (a == nullptr) s.fail_value(key, "expected an array of strings");
  for (const toml::node& e : *a) {
    const auto* str = e.as_string();
    if (str == nullptr) s.fail_value(key, "expected an array of strings");
    out.push_back(str->get());
  }
  return out;
}

PortValueSet value_set(const TomlSection& s, std::string_view key, bool required) {
  PortValueSet set;
  const toml::node* n = s.node(key);
  if (n == nullptr) {
    if (required) s.fail_missing(key);
    return set;
  }
  const toml::array* a = n->as_array();
  if (a == nullptr) s.fail_value(key, "expected an array of integers");
  for (const toml::node& e : *a) {
    const auto* i = e.as_integer();
    if (i == nullptr) s.fail_value(key, "expected an array of integers");
    if (!set.add(i->get())) s.fail_value(key, "more than " + std::to_string(kMaxPortValues) + " values");
  }
  return set;
}

// The unit a port may name for an input, and the factor into the core's unit.
double unit_factor(const TomlSection& s, PortInput input, const std::string& unit) {
  struct Unit {
    PortInput input;
    const char* name;
    double factor;
  };
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  static const Unit kUnits[] = {
      {PortInput::kSpeed, "m/s", 1.0},
      {PortInput::kSpeed, "km/h", 1.0 / 3.6},
      {PortInput::kSpeed, "mph", 0.44704},
      {PortInput::kYawRate, "rad/s", 1.0},
      {PortInput::kYawRate, "deg/s", kDeg},
      {PortInput::kSwa, "deg", 1.0},
      {PortInput::kSwa, "rad", 1.0 / kDeg},
      {PortInput::kSwaRate, "deg/s", 1.0},
      {PortInput::kSwaRate, "rad/s", 1.0 / kDeg},
      {PortInput::kDriverTorque, "Nm", 1.0},
      {PortInput::kDriverTorque, "raw", 1.0},
  };
  std::string allowed;
  for (const Unit& u : kUnits) {
    if (u.input != input) continue;
    if (unit == u.name) return u.factor;
    allowed += std::string(allowed.empty() ? "" : ", ") + u.name;
  }
  s.fail_value("unit", "'" + unit + "' is not a unit of " + to_string(input) + " (one of " + allowed + ")");
}

class PortBuilder {
 public:
  PortBuilder(std::string path, const toml::table& root, const dbc::Database& db)
      : path_(std::move(path)), root_(root), db_(db) {}

  Port build() {
    read_port();
    read_rx();
    read_inputs();
    read_tx();
    add_lanes();
    finish_checks();
    port_.bind();
    return port_;
  }

 private:
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw ConfigError(path_ + ": " + where + ": " + what);
  }

  TomlSection section(const std::string& name, const toml::node* n) const {
    if (n != nullptr && !n->is_table()) fail(name, "expected a table");
    return {path_, name, n != nullptr ? n->as_table() : nullptr};
  }

  std::uint8_t bus_index(const TomlSection& s, const std::string& name, std::string_view key = "bus") const {
    if (const std::uint8_t b = port_.find_bus(name); b != Port::kNoIndex) return b;
    std::string buses;
    for (std::size_t i = 0; i < port_.bus_count; ++i) buses += std::string(i ? ", " : "") + port_.bus_names[i].data();
    s.fail_value(key, "'" + name + "' is not one of [port] buses (" + buses + ")");
  }

  void read_port() {
    const TomlSection p = section("port", root_.get("port"));
    if (!p.present()) fail("[port]", "missing section (it names at least the port and its DBC)");
    const std::string name = p.string("name");
    if (name.empty() || name.size() >= kMaxPortName)
      p.fail_value("name", "must be 1.." + std::to_string(kMaxPortName - 1) + " characters");
    set_name(port_.name, name);
    (void)p.string("dbc");  // resolved by the caller
    const std::vector<std::string> buses = string_list(p, "buses", false);
    const std::vector<std::string> names = buses.empty() ? std::vector<std::string>{"can"} : buses;
    if (names.size() > kMaxBuses) p.fail_value("buses", "at most " + std::to_string(kMaxBuses) + " buses");
    std::set<std::string> seen;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i].empty() || names[i].size() >= kMaxPortName || !seen.insert(names[i]).second) {
        p.fail_value("buses", "bus names must be distinct and 1.." + std::to_string(kMaxPortName - 1) + " characters");
      }
      set_name(port_.bus_names[i], names[i]);
    }
    port_.bus_count = static_cast<std::uint8_t>(names.size());
    lanes_bus_ = p.optional_string("lanes");
    if (lanes_bus_) lanes_bus_index_ = bus_index(p, *lanes_bus_, "lanes");
    const std::string tx = p.choice_or("transmit", {"none", "latctl", "angle", "torque"}, "none");
    port_.tx = tx == "latctl"   ? PortTxKind::kLatctlAngle
               : tx == "angle"  ? PortTxKind::kAngle
               : tx == "torque" ? PortTxKind::kTorque
                                : PortTxKind::kNone;
    p.finish();
  }

  void read_rx() {
    const toml::node* rx = root_.get("rx");
    if (rx == nullptr || !rx->is_table() || rx->as_table()->empty()) {
      fail("[rx]", "missing: a port receives at least one message ([rx.MESSAGE] tables)");
    }
    for (const auto& [key, node] : *rx->as_table()) {
      const std::string name(key.str());
      const std::string where = "rx." + name;
      const TomlSection s = section(where, &node);
      const dbc::Message* m = db_.find_message(name);
      if (m == nullptr) fail(where, "no message " + name + " in the DBC " + db_.file);
      if (m->is_multiplexed()) fail(where, "message " + name + " of " + db_.file + " is multiplexed (not supported)");
      if (m->is_fd()) fail(where, "message " + name + " of " + db_.file + " is CAN FD (not supported)");
      if (m->signals.size() > kMaxPortSignals) {
        fail(where, "message " + name + " of " + db_.file + " has " + std::to_string(m->signals.size()) +
                        " signals, more than " + std::to_string(kMaxPortSignals));
      }
      std::vector<dbc::SignalDesc> signals;
      for (const dbc::Signal& sig : m->signals) signals.push_back(sig.desc);
      apply_ranges(s, *m, signals);

      dbc::MessageDesc desc;
      desc.id = m->id;
      desc.extended = m->extended;
      desc.length = m->length;
      desc.signals = signals;
      desc.e2e = read_e2e(s, *m);
      const std::int64_t period = s.integer_or("period_ms", m->cycle_time_ms ? *m->cycle_time_ms : 0);
      if (period <= 0 || period > 10'000) {
        s.fail_value("period_ms", m->cycle_time_ms ? "must be 1..10000 ms"
                                                   : "must be 1..10000 ms (the DBC gives no GenMsgCycleTime for " +
                                                         name + ", so the port must)");
      }
      desc.cycle_time_ms = static_cast<std::uint32_t>(period);
      const std::uint8_t bus = bus_index(s, s.string_or("bus", port_.bus_names[0].data()));
      const bool own_timeout = s.has("timeout_periods");
      const std::int64_t timeout = s.integer_or("timeout_periods", 0);
      if (own_timeout && (timeout < 1 || timeout > 1000))
        s.fail_value("timeout_periods", "must be 1..1000 (absent: the [rx] timeout)");
      s.finish();
      if (port_.message_count >= kMaxRxMessages)
        fail(where, "more than " + std::to_string(kMaxRxMessages) + " messages");
      const std::uint8_t index = port_.add_message(name, desc, bus);
      port_.messages[index].timeout_periods = static_cast<std::uint32_t>(timeout);
      rx_index_[name] = index;
      rx_db_[name] = m;
    }
  }

  void apply_ranges(const TomlSection& s, const dbc::Message& m, std::vector<dbc::SignalDesc>& signals) const {
    const toml::node* r = s.node("ranges");
    if (r == nullptr) return;
    if (!r->is_table()) s.fail_value("ranges", "expected a table { SIGNAL = [min, max] }");
    for (const auto& [key, node] : *r->as_table()) {
      const std::string sig(key.str());
      std::size_t i = 0;
      while (i < m.signals.size() && m.signals[i].name != sig) ++i;
      if (i == m.signals.size())
        s.fail_value("ranges", "no signal " + sig + " in message " + m.name + " of " + db_.file);
      const toml::array* a = node.as_array();
      const std::optional<double> lo_v = a != nullptr && a->size() == 2 ? (*a)[0].value<double>() : std::nullopt;
      const std::optional<double> hi_v = a != nullptr && a->size() == 2 ? (*a)[1].value<double>() : std::nullopt;
      if (!lo_v || !hi_v) s.fail_value("ranges", sig + ": expected [min, max]");
      const double lo = *lo_v;
      const double hi = *hi_v;
      if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi))
        s.fail_value("ranges", sig + ": needs finite min < max");
      signals[i].minimum = lo;
      signals[i].maximum = hi;
    }
  }

  const dbc::Signal& signal_of(const TomlSection& s, std::string_view key, const dbc::Message& m,
                               const std::string& name) const {
    const dbc::Signal* sig = m.find_signal(name);
    if (sig == nullptr) s.fail_value(key, "no signal " + name + " in message " + m.name + " of " + db_.file);
    return *sig;
  }

  dbc::E2EDesc read_e2e(const TomlSection& s, const dbc::Message& m) const {
    const std::string kind = s.choice_or("checksum", {"none", "latctl_crc8", "toyota"}, "none");
    const std::optional<std::string> checksum_signal = s.optional_string("checksum_signal");
    const std::optional<std::string> counter = s.optional_string("counter");
    dbc::E2EDesc e;
    if (kind == "none") {
      if (counter || checksum_signal) s.fail_value("checksum", "'none' takes no counter or checksum_signal");
      if (m.e2e.profile != dbc::E2EProfile::kNone) {
        s.fail_value("checksum", "'none', but the DBC " + db_.file + " declares E2E protection for " + m.name);
      }
      return e;
    }
    e.profile = kind == "toyota" ? dbc::E2EProfile::kToyotaSum : dbc::E2EProfile::kCrc8J1850Counter4;
    if (kind == "toyota") {
      e.checksum_byte = static_cast<std::uint8_t>(m.length - 1U);
    } else if (!checksum_signal) {
      s.fail_missing("checksum_signal");
    }
    if (checksum_signal) {
      const dbc::Signal& c = signal_of(s, "checksum_signal", m, *checksum_signal);
      const dbc::SignalLayout& l = c.desc.layout;
      const bool whole_byte = l.length == 8 && !l.is_signed && l.value_type == dbc::ValueType::kInteger &&
                              (l.order == dbc::ByteOrder::kIntel ? l.start_bit % 8 == 0 : l.start_bit % 8 == 7);
      if (!whole_byte)
        s.fail_value("checksum_signal", *checksum_signal + " of " + m.name + " is not a whole unsigned byte");
      const auto byte = static_cast<std::uint8_t>(l.start_bit / 8);
      if (kind == "toyota" && byte != m.length - 1U) {
        s.fail_value("checksum_signal", *checksum_signal + " is byte " + std::to_string(byte) + " of " + m.name +
                                            "; Toyota's checksum is the last byte (" + std::to_string(m.length - 1U) +
                                            ")");
      }
      e.checksum_byte = byte;
    }
    if (counter) {
      const dbc::Signal& c = signal_of(s, "counter", m, *counter);
      e.counter = c.desc.layout;
      if (c.desc.factor != 1.0 || c.desc.offset != 0.0)
        s.fail_value("counter", *counter + " is scaled (factor 1, offset 0 needed)");
    } else if (kind == "latctl_crc8") {
      s.fail_missing("counter");
    }
    if (!dbc::e2e_is_valid(e, m.length)) {
      s.fail_value(
          counter ? "counter" : "checksum",
          kind + " does not fit " + m.name + " (" + std::to_string(m.length) +
              " bytes): latctl_crc8 needs a 4-bit unsigned counter, toyota at most 8 bits, neither overlapping "
              "the checksum byte");
    }
    if (m.e2e.profile != dbc::E2EProfile::kNone &&
        (m.e2e.profile != e.profile || m.e2e.checksum_byte != e.checksum_byte ||
         m.e2e.counter.start_bit != e.counter.start_bit)) {
      s.fail_value("checksum", "differs from the E2E profile the DBC " + db_.file + " declares for " + m.name);
    }
    return e;
  }

  // "MESSAGE.SIGNAL" -> a term, the message taken from [rx].
  PortTerm term(const TomlSection& s, std::string_view key, const std::string& ref, PortInput input) {
    const auto dot = ref.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == ref.size()) {
      s.fail_value(key, "'" + ref + "': expected MESSAGE.SIGNAL");
    }
    const std::string msg = ref.substr(0, dot);
    const std::string sig = ref.substr(dot + 1);
    const auto it = rx_index_.find(msg);
    if (it == rx_index_.end()) s.fail_value(key, "'" + ref + "': message " + msg + " has no [rx." + msg + "] table");
    const dbc::Message& m = *rx_db_.at(msg);
    std::size_t i = 0;
    while (i < m.signals.size() && m.signals[i].name != sig) ++i;
    if (i == m.signals.size())
      s.fail_value(key, "'" + ref + "': no signal " + sig + " in message " + msg + " of " + db_.file);
    PortMessage& pm = port_.messages[it->second];
    pm.group = group_of(input);
    used_.insert(msg);
    PortTerm t;
    t.message = it->second;
    t.signal = pm.signals[i];  // with the port's range, if it gave one
    set_name(t.signal_name, sig);
    units_.push_back(m.signals[i].unit);
    return t;
  }

  void read_inputs() {
    const TomlSection in = section("inputs", root_.get("inputs"));
    if (!in.present()) fail("[inputs]", "missing section");
    if (in.has("yaw_rate_rps"))
      in.fail_value("yaw_rate_rps", "renamed yaw_rate_rad_s (every rate in rad/s ends in _rad_s)");
    for (std::size_t k = 0; k < kPortInputCount; ++k) {
      const auto input = static_cast<PortInput>(k);
      const std::string key = to_string(input);
      const TomlSection s = in.subsection(key);
      if (!s.present()) continue;
      PortScalar& sc = port_.input(input);
      units_.clear();
      if (input == PortInput::kEpsState || input == PortInput::kEngage) {
        const PortTerm t = term(s, "signal", s.string("signal"), input);
        const dbc::SignalLayout& l = t.signal.layout;
        if (l.value_type != dbc::ValueType::kInteger || l.length > 32 || t.signal.factor != 1.0 ||
            t.signal.offset != 0.0) {
          s.fail_value("signal", "an enumerated input needs an unscaled integer signal of at most 32 bits");
        }
        sc.terms[0] = t;
        sc.count = 1;
        if (input == PortInput::kEpsState) {
          port_.eps_ready = value_set(s, "ready", true);
          port_.eps_active = value_set(s, "active", false);
          port_.eps_fault = value_set(s, "fault", false);
        } else {
          port_.engage_on = value_set(s, "on", true);
        }
      } else {
        const std::vector<std::string> refs = string_list(s, "signals", true);
        if (refs.empty() || refs.size() > kMaxPortTerms) {
          s.fail_value("signals", "1.." + std::to_string(kMaxPortTerms) + " signals");
        }
        const bool mean = s.choice_or("combine", {"sum", "mean"}, "sum") == "mean";
        for (const std::string& r : refs) {
          PortTerm t = term(s, "signals", r, input);
          t.weight = mean ? 1.0 / static_cast<double>(refs.size()) : 1.0;
          sc.terms[sc.count++] = t;
        }
        const std::string unit = s.string("unit");
        const double factor = unit_factor(s, input, unit);
        for (std::size_t i = 0; i < refs.size(); ++i) {
          if (!units_[i].empty() && unit != "raw" && units_[i] != unit) {
            s.fail_value("unit",
                         "'" + unit + "', but the DBC " + db_.file + " gives " + refs[i] + " in '" + units_[i] + "'");
          }
        }
        const double scale = s.number_or("scale", 1.0);
        if (!(scale != 0.0) || (unit == "raw" && !s.has("scale"))) {
          s.fail_value("scale",
                       unit == "raw" ? "a raw-unit input needs its scale to the core's unit" : "must be non-zero");
        }
        sc.scale = factor * scale;
        sc.offset = s.number_or("offset", 0.0);
      }
      s.finish();
    }
    in.finish();
    for (const PortInput required :
         {PortInput::kSpeed, PortInput::kYawRate, PortInput::kSwa, PortInput::kEpsState, PortInput::kEngage}) {
      if (port_.input(required).count == 0)
        fail("[inputs]", std::string("missing [inputs.") + to_string(required) + "]");
    }
  }

  // The index of a signal of the command message, by name.
  std::uint8_t tx_signal(const TomlSection& s, std::string_view key, const dbc::Message& m,
                         const std::string& name) const {
    for (std::size_t i = 0; i < m.signals.size(); ++i) {
      if (m.signals[i].name == name) return static_cast<std::uint8_t>(i);
    }
    s.fail_value(key, "no signal " + name + " in message " + m.name + " of " + db_.file);
  }

  void tx_constants(const TomlSection& s, std::string_view key, const dbc::Message& m,
                    std::array<PortTxConstant, kMaxTxConstants>& out, std::uint8_t& count) const {
    const toml::node* n = s.node(key);
    if (n == nullptr) return;
    if (!n->is_table()) s.fail_value(key, "expected a table { SIGNAL = value }");
    for (const auto& [k, v] : *n->as_table()) {
      const std::string sig(k.str());
      const std::optional<double> value = v.value<double>();
      if (!value || !std::isfinite(*value)) s.fail_value(key, sig + ": expected a number");
      if (count >= kMaxTxConstants) s.fail_value(key, "more than " + std::to_string(kMaxTxConstants) + " signals");
      const std::uint8_t index = tx_signal(s, key, m, sig);
      const dbc::SignalDesc& d = port_.tx_message.message.signals[index];
      if (*value < d.minimum || *value > d.maximum)
        s.fail_value(key, sig + " = " + std::to_string(*value) + " is outside its range in the DBC " + db_.file);
      out[count++] = {index, *value};
    }
  }

  std::vector<double> number_list(const TomlSection& s, std::string_view key) const {
    const toml::node* n = s.node(key);
    if (n == nullptr) s.fail_missing(key);
    const toml::array* a = n->as_array();
    if (a == nullptr || a->empty() || a->size() > kMaxRatePoints)
      s.fail_value(key, "expected 1.." + std::to_string(kMaxRatePoints) + " numbers");
    std::vector<double> out;
    for (const toml::node& e : *a) {
      const std::optional<double> v = e.value<double>();
      if (!v || !std::isfinite(*v)) s.fail_value(key, "expected 1.." + std::to_string(kMaxRatePoints) + " numbers");
      out.push_back(*v);
    }
    return out;
  }

  double positive(const TomlSection& s, std::string_view key) const {
    const double v = s.number(key);
    if (!(std::isfinite(v) && v > 0.0)) s.fail_value(key, "must be > 0");
    return v;
  }

  double non_negative(const TomlSection& s, std::string_view key, double fallback) const {
    const double v = s.number_or(key, fallback);
    if (!(std::isfinite(v) && v >= 0.0)) s.fail_value(key, "must be >= 0");
    return v;
  }

  void read_tx() {
    const toml::node* node = root_.get("tx");
    const bool car = port_.car_command();
    if (!car) {
      if (node != nullptr) fail("[tx]", "given, but [port] transmit is not \"angle\" or \"torque\"");
      return;
    }
    const TomlSection s = section("tx", node);
    if (!s.present()) fail("[tx]", "missing: [port] transmit names a car command message, [tx] describes it");
    PortTx& tx = port_.tx_message;
    const std::string name = s.string("message");
    const dbc::Message* m = db_.find_message(name);
    if (m == nullptr) s.fail_value("message", "no message " + name + " in the DBC " + db_.file);
    if (m->is_multiplexed() || m->is_fd() || m->signals.size() > kMaxPortSignals)
      s.fail_value("message", name + " of " + db_.file + " is multiplexed, CAN FD or has too many signals");
    std::vector<dbc::SignalDesc> signals;
    for (const dbc::Signal& sig : m->signals) signals.push_back(sig.desc);
    apply_ranges(s, *m, signals);
    PortMessage& pm = tx.message;
    pm.desc.id = m->id;
    pm.desc.extended = m->extended;
    pm.desc.length = m->length;
    pm.desc.e2e = read_e2e(s, *m);
    if (pm.desc.e2e.profile == dbc::E2EProfile::kNone)
      s.fail_value("checksum", "a command message needs its checksum (\"latctl_crc8\" or \"toyota\")");
    for (std::size_t i = 0; i < signals.size(); ++i) pm.signals[i] = signals[i];
    pm.signal_count = static_cast<std::uint8_t>(signals.size());
    pm.bus = 0;
    set_name(pm.name, name);
    const std::string bus = s.string_or("bus", port_.bus_names[0].data());
    if (bus_index(s, bus) != 0) s.fail_value("bus", "the command goes out on the first of [port] buses");
    const std::int64_t period = s.integer_or("period_ms", m->cycle_time_ms ? *m->cycle_time_ms : 0);
    if (period <= 0 || period > 1000) s.fail_value("period_ms", "must be 1..1000 ms (the DBC gives none: give it)");
    tx.period_ms = static_cast<std::uint32_t>(period);

    const std::vector<std::string> request = string_list(s, "request", true);
    if (request.empty() || request.size() > kMaxTxRequestSignals)
      s.fail_value("request", "1.." + std::to_string(kMaxTxRequestSignals) + " request signals");
    for (const std::string& r : request) {
      const std::uint8_t i = tx_signal(s, "request", *m, r);
      const dbc::SignalLayout& l = pm.signals[i].layout;
      if (l.length != 1 || l.is_signed) s.fail_value("request", r + " of " + name + " is not a 1-bit unsigned signal");
      tx.request[tx.request_count++] = i;
    }
    const std::string command = s.string("command");
    tx.command = tx_signal(s, "command", *m, command);
    const dbc::SignalDesc& c = pm.signals[tx.command];
    const std::string unit = m->signals[tx.command].unit;
    if (port_.tx == PortTxKind::kAngle && !unit.empty() && unit != "deg")
      s.fail_value("command", command + " of " + name + " is in '" + unit + "'; an angle command is in deg");
    tx_constants(s, "set", *m, tx.constants, tx.constant_count);
    tx_constants(s, "set_while_request", *m, tx.while_request, tx.while_request_count);

    const TomlSection lim = s.subsection("limits");
    if (!lim.present()) s.fail_missing("limits");
    if (port_.tx == PortTxKind::kAngle) {
      tx.max_angle_deg = positive(lim, "max_angle_deg");
      if (tx.max_angle_deg > std::fmax(std::fabs(c.minimum), std::fabs(c.maximum)) || -tx.max_angle_deg < c.minimum ||
          tx.max_angle_deg > c.maximum)
        lim.fail_value("max_angle_deg", "beyond the range of " + command + " in the DBC " + db_.file);
      const std::vector<double> v = number_list(lim, "rate_speeds_mps");
      const std::vector<double> up = number_list(lim, "rate_up_deg_per_frame");
      const std::vector<double> down = number_list(lim, "rate_down_deg_per_frame");
      if (up.size() != v.size() || down.size() != v.size())
        lim.fail_value("rate_up_deg_per_frame",
                       "rate_speeds_mps, rate_up_deg_per_frame and rate_down_deg_per_frame "
                       "need the same number of values");
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (i > 0 && !(v[i] > v[i - 1])) lim.fail_value("rate_speeds_mps", "must increase");
        if (!(up[i] >= c.factor) || !(down[i] >= c.factor)) {
          lim.fail_value(
              up[i] >= c.factor ? "rate_down_deg_per_frame" : "rate_up_deg_per_frame",
              "each rate must be at least one quantum of " + command + " (" + std::to_string(c.factor) + " deg)");
        }
        tx.rate_speeds_mps[i] = v[i];
        tx.rate_up_deg[i] = up[i];
        tx.rate_down_deg[i] = down[i];
      }
      tx.rate_points = static_cast<std::uint8_t>(v.size());
    } else {
      if (c.factor != 1.0 || c.offset != 0.0 || c.layout.value_type != dbc::ValueType::kInteger || !c.layout.is_signed)
        s.fail_value("command", command + " of " + name + " is not a signed unscaled integer (torque command units)");
      core::TorqueLoopParams& p = tx.torque;
      p.max = positive(lim, "max");
      p.rate_up_per_frame = positive(lim, "rate_up_per_frame");
      p.rate_down_per_frame = positive(lim, "rate_down_per_frame");
      p.max_error_to_measured = non_negative(lim, "max_error_to_measured", 0.0);
      for (const char* k : {"max", "rate_up_per_frame", "rate_down_per_frame", "max_error_to_measured"}) {
        const double v = lim.number_or(k, 0.0);
        if (v != std::floor(v)) lim.fail_value(k, "must be a whole number of command units");
      }
      if (-p.max < c.minimum || p.max > c.maximum)
        lim.fail_value("max", "beyond the range of " + command + " in the DBC " + db_.file +
                                  " (give its physical range in [tx] ranges)");
      if (p.rate_up_per_frame > p.max || p.rate_down_per_frame > p.max || p.max_error_to_measured > p.max)
        lim.fail_value("max", "a rate or the error to the measured torque is larger than max");
      if (p.max_error_to_measured > 0.0) {
        const std::vector<std::string> refs = string_list(lim, "measured_torque", true);
        if (refs.empty() || refs.size() > kMaxPortTerms)
          lim.fail_value("measured_torque", "1.." + std::to_string(kMaxPortTerms) + " signals");
        PortScalar& sc = tx.eps_torque;
        for (const std::string& r : refs) {
          // Read from [rx] like an input; the EPS group's timeout applies.
          PortTerm t = term(lim, "measured_torque", r, PortInput::kDriverTorque);
          sc.terms[sc.count++] = t;
        }
        sc.scale = lim.number_or("measured_scale", 1.0);
        if (!(std::isfinite(sc.scale) && sc.scale != 0.0)) lim.fail_value("measured_scale", "must be non-zero");
      } else if (lim.has("measured_torque") || lim.has("measured_scale")) {
        lim.fail_value("measured_torque", "given, but max_error_to_measured is 0 (no rule uses it)");
      }
      tx.rt_max_delta = non_negative(lim, "rt_max_delta", 0.0);
      if (tx.rt_max_delta != std::floor(tx.rt_max_delta))
        lim.fail_value("rt_max_delta", "must be a whole number of command units");
      if (tx.rt_max_delta > 0.0) {
        const double interval = positive(lim, "rt_interval_ms");
        if (interval != std::floor(interval) || interval > 60'000.0)
          lim.fail_value("rt_interval_ms", "must be a whole number of milliseconds up to 60000");
        tx.rt_interval_ms = static_cast<std::uint32_t>(interval);
        // The stage grows the torque by at most rate_up per frame; the real-time check must not refuse that: the
        // frames of one window (one more than fit in it, as the window ends after its interval has passed).
        const double frames = std::floor(interval / static_cast<double>(tx.period_ms)) + 1.0;
        if (p.rate_up_per_frame * frames > tx.rt_max_delta)
          lim.fail_value("rt_max_delta", "rate_up_per_frame x " + std::to_string(static_cast<int>(frames)) +
                                             " frames of rt_interval_ms exceeds it: the stage's own growth would be "
                                             "refused");
      } else if (lim.has("rt_interval_ms")) {
        lim.fail_value("rt_interval_ms", "given, but rt_max_delta is 0 (no rule uses it)");
      }
      const TomlSection g = s.subsection("torque_loop");
      if (!g.present()) s.fail_missing("torque_loop");
      p.kp_per_deg = non_negative(g, "kp_per_deg", 0.0);
      p.ki_per_deg_s = non_negative(g, "ki_per_deg_s", 0.0);
      p.kd_per_deg_s = non_negative(g, "kd_per_deg_s", 0.0);
      p.integral_max = non_negative(g, "integral_max", 0.0);
      if (!(p.kp_per_deg > 0.0)) g.fail_value("kp_per_deg", "must be > 0");
      if (p.integral_max > p.max) g.fail_value("integral_max", "must be <= [tx.limits] max");
      g.finish();
    }
    lim.finish();
    s.finish();
  }

  void add_lanes() {
    if (!lanes_bus_) return;
    const std::uint8_t bus = lanes_bus_index_;
    const Port builtin = latctl_port();
    for (std::size_t i = 0; i < builtin.message_count; ++i) {
      const PortMessage& m = builtin.messages[i];
      if (m.lane == LaneRole::kNone) continue;
      for (std::size_t j = 0; j < port_.message_count; ++j) {
        if (port_.messages[j].bus == bus && port_.messages[j].desc.id == m.desc.id &&
            port_.messages[j].desc.extended == m.desc.extended) {
          fail("[port] lanes", "the lane frame " + std::string(m.name.data()) + " (id " + std::to_string(m.desc.id) +
                                   ") clashes with [rx." + port_.messages[j].name.data() + "] on bus " + *lanes_bus_);
        }
      }
      const std::uint8_t index = port_.add_message(m.name.data(), m.desc, bus, m.lane);
      if (index == Port::kNoIndex)
        fail("[port] lanes", "more than " + std::to_string(kMaxRxMessages) + " messages with the lane frames");
    }
    port_.has_lanes = true;
  }

  void finish_checks() {
    config::check_top_level(path_, root_, {"port", "rx", "inputs", "tx"});
    for (const auto& [name, index] : rx_index_) {
      if (used_.count(name) == 0) fail("rx." + name, "no input reads this message (remove it, or map a signal of it)");
    }
    if (port_.tx == PortTxKind::kLatctlAngle) {
      const Port builtin = latctl_port();
      port_.own_tx_ids = builtin.own_tx_ids;
      port_.own_tx_count = builtin.own_tx_count;
    }
    if (port_.car_command()) {
      const PortMessage& m = port_.tx_message.message;
      for (std::size_t j = 0; j < port_.message_count; ++j) {
        if (port_.messages[j].bus == 0 && port_.messages[j].desc.id == m.desc.id && !m.desc.extended) {
          fail("tx", "the command message " + std::string(m.name.data()) + " is also received ([rx." +
                         port_.messages[j].name.data() + "])");
        }
      }
      if (!m.desc.extended) {
        port_.own_tx_ids[0] = m.desc.id;
        port_.own_tx_count = 1;
      }
    }
  }

  std::string path_;
  const toml::table& root_;
  const dbc::Database& db_;
  Port port_;
  std::optional<std::string> lanes_bus_;
  std::uint8_t lanes_bus_index_ = 0;  // of lanes_bus_, checked by read_port()
  std::map<std::string, std::uint8_t> rx_index_;
  std::map<std::string, const dbc::Message*> rx_db_;
  std::set<std::string> used_;
  std::vector<std::string> units_;
};

}  // namespace

LoadedPort load_port_file(const std::string& path) {
  config::refuse_directory(path + ":", path);
  const toml::table root = config::parse_toml_file(path);
  const toml::node* p = root.get("port");
  if (p == nullptr || !p->is_table()) throw ConfigError(path + ": missing section [port]");
  const TomlSection ps(path, "port", p->as_table());
  LoadedPort out;
  out.path = path;
  out.dbc_path = find_dbc(path, ps.string("dbc"));
  dbc::Database db;
  try {
    db = dbc::load_dbc_file(out.dbc_path);
  } catch (const dbc::DbcError& e) {
    throw ConfigError(path + ": [port] dbc: " + e.what());
  }
  for (const dbc::Warning& w : db.warnings)
    out.warnings.push_back(db.file + ":" + std::to_string(w.line) + ": " + w.message);
  out.port = PortBuilder(path, root, db).build();
  return out;
}

}  // namespace latctl::app
