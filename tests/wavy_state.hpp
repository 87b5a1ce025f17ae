#pragma once
// A state of the flow unknowns with every field non-uniform and non-zero velocities, to
// exercise every term of the residual (Jacobian checks).
#include <cmath>
#include <vector>

#include "zerog/continuum/flow_problem.hpp"

namespace zerog::testing {

inline std::vector<double> wavy_state(const continuum::FlowGrid& g) {
  std::vector<double> q(g.size());
  const int n = g.field("n"), T = g.field("T");
  for (std::size_t k = 0; k < q.size(); ++k) {
    const double w = std::sin(0.37 * k + 0.2) * 0.2;
    const int field = static_cast<int>(k % g.fields);
    q[k] = field == n ? 1.0 + w : field == T ? 0.8 + w : 0.3 * w;
  }
  return q;
}

}  // namespace zerog::testing
