// Shared by the gain-table tool tests: the scratch folders and file helpers of support/scratch.hpp, and the relative
// gain error the accuracy bar is stated in (docs/gain-table.md): ||K_a - K_b||_inf / ||K_b||_inf.
#pragma once

#include "latctl/core/types.hpp"
#include "support/scratch.hpp"

namespace latctl::test {

inline double relative_gain_error(const core::Gain& k, const core::Gain& exact) {
  return (k - exact).cwiseAbs().maxCoeff() / exact.cwiseAbs().maxCoeff();
}

}  // namespace latctl::test
