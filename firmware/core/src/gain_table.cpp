// Fixed-capacity gain table: validation on assign, interpolation on lookup. Lookup is the per-cycle path, so it
// is noexcept, allocation-free and O(log n).
#include "latctl/core/gain_table.hpp"

#include <algorithm>
#include <cmath>

namespace latctl::core {

namespace {

Gain to_gain(const GainRow& r) noexcept { return Gain(r[0], r[1], r[2], r[3]); }

}  // namespace

const char* to_string(GainTable::Status s) noexcept {
  switch (s) {
    case GainTable::Status::kOk: return "ok";
    case GainTable::Status::kEmpty: return "fewer than 2 entries";
    case GainTable::Status::kTooMany: return "more entries than the table capacity";
    case GainTable::Status::kSizeMismatch: return "speed and gain counts differ";
    case GainTable::Status::kNotMonotonic: return "speeds not strictly increasing (by at least 1e-6 m/s)";
    case GainTable::Status::kNonFinite: return "non-finite speed or gain";
    case GainTable::Status::kOutOfRange: return "speed outside [0, 1000] m/s or |gain| > 1e6";
  }
  return "unknown status";
}

GainTable::Status GainTable::assign(std::span<const double> speeds_mps, std::span<const GainRow> gains) noexcept {
  if (speeds_mps.size() != gains.size()) return Status::kSizeMismatch;
  return assign_entries(
      speeds_mps.size(), [&](std::size_t i) { return speeds_mps[i]; }, [&](std::size_t i) { return gains[i]; });
}

// Slope at grid node j for column c: the derivative there of the parabola through the node and its two
// neighbours (Bessel's choice; one-sided parabola at the ends). It makes the Hermite cubic below exact for
// quadratics on any grid and C1 across nodes, from local data only: no spline solve at assign(), no extra storage.
double GainTable::node_slope(std::size_t j, std::size_t c) const noexcept {
  const auto secant = [&](std::size_t i) { return (gains_[i + 1][c] - gains_[i][c]) / (speeds_[i + 1] - speeds_[i]); };
  const auto width = [&](std::size_t i) { return speeds_[i + 1] - speeds_[i]; };
  const std::size_t n = size_;
  if (n == 2) return secant(0);
  if (j == 0) return secant(0) - (secant(1) - secant(0)) * width(0) / (width(0) + width(1));
  if (j == n - 1) {
    return secant(n - 2) + (secant(n - 2) - secant(n - 3)) * width(n - 2) / (width(n - 2) + width(n - 3));
  }
  return (width(j) * secant(j - 1) + width(j - 1) * secant(j)) / (width(j - 1) + width(j));
}

Gain GainTable::lookup(double v_mps) const noexcept {
  if (!valid()) return Gain::Zero();
  if (!(v_mps > speeds_[0])) return to_gain(gains_[0]);  // also catches NaN
  const std::size_t last = size_ - 1;
  if (!(v_mps < speeds_[last])) return to_gain(gains_[last]);
  // First grid speed strictly above v: the interval is [hi-1, hi].
  const auto* const begin = speeds_.data();
  const auto hi = static_cast<std::size_t>(std::upper_bound(begin, begin + size_, v_mps) - begin);
  const std::size_t lo = hi - 1;
  const double h = speeds_[hi] - speeds_[lo];
  const double t = (v_mps - speeds_[lo]) / h;
  // Cubic Hermite basis on [lo, hi].
  const double t2 = t * t;
  const double t3 = t2 * t;
  const double h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
  const double h10 = t3 - 2.0 * t2 + t;
  const double h01 = -2.0 * t3 + 3.0 * t2;
  const double h11 = t3 - t2;
  Gain k;
  for (std::size_t c = 0; c < 4; ++c) {
    k(static_cast<Eigen::Index>(c)) =
        h00 * gains_[lo][c] + h01 * gains_[hi][c] + h * (h10 * node_slope(lo, c) + h11 * node_slope(hi, c));
  }
  return k;
}

}  // namespace latctl::core
