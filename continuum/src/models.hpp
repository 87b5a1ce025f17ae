#pragma once
// The continuum model of a problem, as one object for a row's evaluation or an output.
#include <stdexcept>
#include <string>

#include "grad13.hpp"
#include "navier_stokes.hpp"

namespace zerog::continuum {

/// Calls visit(equations) with the model's equations (NavierStokes, or Grad13 for Grad13 and R13) on scalar S.
/// A grid laid out for the other model is a programming error (the rows would read past q).
template <class S, class Read, class Visit>
decltype(auto) with_model(const FlowProblem& p, const FlowGrid& g, Read read, Visit&& visit) {
  if (g.fields != p.grid({g.nx, g.ny}).fields)
    throw std::logic_error("with_model: the grid holds " + std::to_string(g.fields) +
                           " fields a cell, not those of the problem's model (FlowProblem::grid)");
  if (p.thirteen_moments()) return visit(Grad13<S, Read>(p, g, read));
  return visit(NavierStokes<S, Read>(p, g, read));
}

}  // namespace zerog::continuum
