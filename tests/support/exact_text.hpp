// Numbers written for another program to read back exactly: " %.17g" round-trips every double, so a reference
// computed from the text (SciPy, in the live cross-checks) sees the very values the C++ used.
#pragma once

#include <cstdio>
#include <sstream>

namespace latctl::test {

inline void put(std::ostringstream& os, double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, " %.17g", x);
  os << buf;
}

// Every entry of a matrix, row by row.
template <typename M>
void put_all(std::ostringstream& os, const M& m) {
  for (int i = 0; i < m.rows(); ++i)
    for (int j = 0; j < m.cols(); ++j) put(os, m(i, j));
}

}  // namespace latctl::test
