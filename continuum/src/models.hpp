#pragma once
// The continuum model of a problem, as one object for a row's evaluation or an output.
#include <span>
#include <stdexcept>
#include <string>

#include "grad13.hpp"
#include "navier_stokes.hpp"
#include "r13.hpp"

namespace zerog::continuum {

// Each row of kContinuumModels and its FlowModel, in the same order.
static_assert(kContinuumModels[static_cast<std::size_t>(FlowModel::navier_stokes)].key == "navier-stokes");
static_assert(kContinuumModels[static_cast<std::size_t>(FlowModel::grad13)].key == "grad13");
static_assert(kContinuumModels[static_cast<std::size_t>(FlowModel::r13)].key == "r13");

/// The unknowns of a model's grid (FlowProblem::grid).
inline std::span<const Unknown> model_unknowns(FlowModel model) {
  if (model == FlowModel::navier_stokes) return navier_stokes_unknowns;
  return thirteen_moment_unknowns;
}

/// Calls visit(equations) with the model's equations (NavierStokes, Grad13 or R13) on scalar S.
/// A grid laid out for the other model is a programming error (the rows would read past q).
template <class S, class Read, class Visit>
decltype(auto) with_model(const FlowProblem& p, const FlowGrid& g, Read read, Visit&& visit) {
  if (g.unknowns.data() != model_unknowns(p.model).data())
    throw std::logic_error("with_model: the grid holds " + std::to_string(g.fields) +
                           " fields a cell, not the unknowns of the problem's model (FlowProblem::grid)");
  switch (p.model) {
    case FlowModel::grad13: return visit(Grad13<S, Read>(p, g, read));
    case FlowModel::r13: return visit(R13<S, Read>(p, g, read));
    default: return visit(NavierStokes<S, Read>(p, g, read));
  }
}

}  // namespace zerog::continuum
