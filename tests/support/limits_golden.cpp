#include "support/limits_golden.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "support/test_paths.hpp"

namespace latctl::test {
namespace {

constexpr const char* kHeader =
    "vehicle_file,vehicle,max_lateral_accel_mps2,max_lateral_jerk_mps3,speed_mps,angle_limit_deg,rate_limit_deg_s,"
    "angle_bound_by,rate_bound_by";

double number(const std::string& text, const std::string& where) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) throw std::runtime_error(where + ": not a number: " + text);
  return v;
}

}  // namespace

std::filesystem::path limits_golden_path() { return source_dir() / "tests" / "data" / "steering_limits_golden.csv"; }

std::vector<LimitsGoldenRow> read_limits_golden(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  std::string line;
  if (!std::getline(in, line) || line != kHeader) throw std::runtime_error(path.string() + ":1: unexpected header");
  std::vector<LimitsGoldenRow> rows;
  for (int n = 2; std::getline(in, line); ++n) {
    const std::string where = path.string() + ":" + std::to_string(n);
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string field; std::getline(ss, field, ',');) f.push_back(field);
    if (f.size() != 9) throw std::runtime_error(where + ": expected 9 fields");
    rows.push_back({f[0], f[1], number(f[2], where), number(f[3], where), number(f[4], where), number(f[5], where),
                    number(f[6], where), f[7], f[8]});
  }
  if (rows.empty()) throw std::runtime_error(path.string() + ": no rows");
  return rows;
}

bool limits_agree(double actual, double expected) { return std::fabs(actual - expected) <= 1e-9 * std::fabs(expected); }

}  // namespace latctl::test
