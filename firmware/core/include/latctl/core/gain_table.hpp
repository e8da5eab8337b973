// Speed-indexed LQR gain table with fixed capacity: the firmware's only source of K (no Riccati solve on board).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "latctl/core/types.hpp"

namespace latctl::core {

inline constexpr std::size_t kGainTableCapacity = 1024;

// Plausibility bounds of a table (checked by assign): they keep every lookup finite whatever file was loaded
// (slopes are gain differences over speed spacings), and no real LQR gain or road speed comes near them.
inline constexpr double kGainTableMaxAbsGain = 1e6;  // rad per unit of error state
inline constexpr double kGainTableMaxSpeed_mps = 1000.0;
inline constexpr double kGainTableMinSpacing_mps = 1e-6;

// One row as stored: K for u = -K e (u front-wheel angle in rad; e in m, m/s, rad, rad/s).
using GainRow = std::array<double, 4>;

// What a table was made from: the input hash of its generator's inputs (config::gain_input_hash of the vehicle
// file; docs/gain-table.md, "Identity") and the sample period its gains were solved for. The front ends compare the
// hash with the vehicle file they run with; the controller compares the period with its own.
struct GainTableIdentity {
  std::uint64_t input_hash = 0;
  double period_s = 0.0;  // 0: unknown (a table without an identity is refused by the controller)
};

class GainTable {
 public:
  enum class Status { kOk, kEmpty, kTooMany, kSizeMismatch, kNotMonotonic, kNonFinite, kOutOfRange };

  // Copies the grid in and clears the identity (set_identity() gives the new one). On any error the previous
  // contents are kept unchanged (a bad table never replaces a good one). Grid: finite, speeds in
  // [0, kGainTableMaxSpeed_mps] increasing by at least kGainTableMinSpacing_mps, |gains| <= kGainTableMaxAbsGain, at
  // least 2 entries, at most capacity.
  [[nodiscard]] Status assign(std::span<const double> speeds_mps, std::span<const GainRow> gains) noexcept;

  // The same from a generator: speed(i) and gains(i) for i in [0, n) are each called twice (validate, then copy),
  // so sources that are not in memory as arrays (a byte blob, compiled-in data) need no temporary copy.
  template <typename SpeedFn, typename RowFn>
  [[nodiscard]] Status assign_entries(std::size_t n, SpeedFn&& speed, RowFn&& gains) noexcept;

  // K at speed v: interpolated between grid speeds, clamped to the first/last entry outside the grid.
  // Interpolation is a cubic Hermite with Bessel (three-point parabola) slopes: exact for quadratics, C1,
  // local (4 neighbouring entries): on the shipped 0.1 m/s grid its worst relative error is 5.5e-6 against the
  // 1e-4 bar, 7x better than linear interpolation (docs/gain-table.md has the numbers).
  // A non-finite v returns the lowest-speed entry. Without a valid() table it returns K = 0 (never reads
  // outside the stored entries); callers must not engage without a valid table.
  [[nodiscard]] Gain lookup(double v_mps) const noexcept;

  [[nodiscard]] bool valid() const noexcept { return size_ >= 2; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] double min_speed_mps() const noexcept { return speeds_[0]; }
  [[nodiscard]] double max_speed_mps() const noexcept { return size_ ? speeds_[size_ - 1] : 0.0; }
  [[nodiscard]] double speed(std::size_t i) const noexcept { return speeds_[i]; }
  [[nodiscard]] const GainRow& row(std::size_t i) const noexcept { return gains_[i]; }

  void set_identity(const GainTableIdentity& identity) noexcept { identity_ = identity; }
  [[nodiscard]] const GainTableIdentity& identity() const noexcept { return identity_; }

 private:
  [[nodiscard]] double node_slope(std::size_t j, std::size_t c) const noexcept;

  std::array<double, kGainTableCapacity> speeds_{};
  std::array<GainRow, kGainTableCapacity> gains_{};
  std::size_t size_ = 0;
  GainTableIdentity identity_{};
};

// The checks of GainTable::assign without a table (for writers that must not produce what the firmware rejects).
template <typename SpeedFn, typename RowFn>
[[nodiscard]] GainTable::Status validate_gain_entries(std::size_t n, SpeedFn&& speed, RowFn&& gains,
                                                      std::size_t* bad_entry = nullptr) noexcept {
  using Status = GainTable::Status;
  if (n < 2) return Status::kEmpty;
  if (n > kGainTableCapacity) return Status::kTooMany;
  double previous = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (bad_entry) *bad_entry = i;
    const double v = speed(i);
    const GainRow r = gains(i);
    if (!(std::isfinite(v) && std::isfinite(r[0]) && std::isfinite(r[1]) && std::isfinite(r[2]) &&
          std::isfinite(r[3]))) {
      return Status::kNonFinite;
    }
    if (!(v >= 0.0 && v <= kGainTableMaxSpeed_mps) || !(std::fabs(r[0]) <= kGainTableMaxAbsGain) ||
        !(std::fabs(r[1]) <= kGainTableMaxAbsGain) || !(std::fabs(r[2]) <= kGainTableMaxAbsGain) ||
        !(std::fabs(r[3]) <= kGainTableMaxAbsGain)) {
      return Status::kOutOfRange;
    }
    if (i > 0 && !(v - previous >= kGainTableMinSpacing_mps)) return Status::kNotMonotonic;
    previous = v;
  }
  if (bad_entry) *bad_entry = 0;
  return Status::kOk;
}

template <typename SpeedFn, typename RowFn>
GainTable::Status GainTable::assign_entries(std::size_t n, SpeedFn&& speed, RowFn&& gains) noexcept {
  // Validate everything before touching the stored table: a rejected override leaves the old one in use.
  if (const Status s = validate_gain_entries(n, speed, gains); s != Status::kOk) return s;
  for (std::size_t i = 0; i < n; ++i) {
    speeds_[i] = speed(i);
    gains_[i] = gains(i);
  }
  size_ = n;
  identity_ = GainTableIdentity{};
  return Status::kOk;
}

// Human-readable reason for a rejected assign() (static storage, for error messages).
[[nodiscard]] const char* to_string(GainTable::Status s) noexcept;

}  // namespace latctl::core
