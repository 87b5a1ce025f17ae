#include "zerog/coupling/knudsen_layer.hpp"

#include "zerog/core/continuum_models.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

namespace zerog::coupling {
namespace {

/// The layer function at distance eta (lambda_w).
double layer_at(double eta) {
  const auto& f = kElasticDiskKnudsenLayer;
  constexpr double kEnd = kKnudsenLayerDepth;
  if (eta <= f.front().distance) return f.front().defect;
  if (eta >= kEnd) return 0.0;
  for (std::size_t k = 1; k < f.size(); ++k)
    if (eta <= f[k].distance)
      return f[k - 1].defect + (f[k].defect - f[k - 1].defect) * (eta - f[k - 1].distance) /
                                   (f[k].distance - f[k - 1].distance);
  return f.back().defect * (kEnd - eta) / (kEnd - f.back().distance);
}

}  // namespace

double knudsen_layer_mean(double from, double to) {
  constexpr int kSamples = 400;  // midpoint rule: the function is piecewise linear, 1e-6 here
  double sum = 0;
  for (int s = 0; s < kSamples; ++s) sum += layer_at(from + (to - from) * (s + 0.5) / kSamples);
  return sum / kSamples;
}

nlohmann::json add_knudsen_layer(FieldSet& continuum) {
  const auto& parameters = continuum.parameters;
  const bool kinetic = parameters.contains("continuum") && parameters["continuum"].value("walls", "") == "kinetic";
  if (!kinetic) return {{"applied", false}, {"why", "fixed walls: the continuum has neither the jump nor its layer"}};
  const auto& model = continuum_model(parameters["continuum"].value("model", "navier-stokes"));
  if (model.own_knudsen_layer)
    return {{"applied", false}, {"why", std::string(model.label) + " has Knudsen layers of its own"}};
  auto field = [&](const char* name) -> std::vector<double>& {
    for (auto& f : continuum.fields)
      if (f.name == name) return f.value;
    throw std::runtime_error(std::string("add_knudsen_layer: no field ") + name);
  };
  std::vector<double>&T = field("T"), &n = field("n");
  const std::vector<double>&q_x = field("q_x"), &q_y = field("q_y");
  const FieldGrid& g = continuum.grid;
  std::vector<double> dT(g.cells(), 0.0);
  double reduced_gradient = 0;  // the largest lambda_w |dT/dn| / T at a wall bin
  double narrowest = 1e300;     // the least box width between the walls, in lambda_w
  nlohmann::json walls = nlohmann::json::array();
  const auto& kinds = parameters.value("walls", nlohmann::json::object());
  for (int axis = 0; axis < 2; ++axis) {
    if (kinds.value(axis == 0 ? "x" : "y", "") != "thermal") continue;
    const int along = axis == 0 ? g.ny : g.nx, across = axis == 0 ? g.nx : g.ny;
    const double h = axis == 0 ? g.dx() : g.dy();
    for (int high = 0; high < 2; ++high) {
      walls.push_back(axis == 0 ? (high ? "right" : "left") : (high ? "top" : "bottom"));
      auto bin = [&](int t, int depth) {
        const int k = high ? across - 1 - depth : depth;
        return axis == 0 ? g.index(k, t) : g.index(t, k);
      };
      for (int t = 0; t < along; ++t) {
        const std::size_t wall_bin = bin(t, 0);
        const double T_w = T[wall_bin], n_w = n[wall_bin];
        if (!(T_w > 0) || !(n_w > 0)) continue;
        const double q_in = (axis == 0 ? q_x : q_y)[wall_bin] * (high ? -1.0 : 1.0);
        const double gradient = -q_in / (2.0 * std::sqrt(T_w / std::numbers::pi));  // -q_n / kappa0
        const double lambda_w = 1.0 / (2.0 * std::sqrt(std::numbers::pi) * n_w);   // sigma
        reduced_gradient = std::max(reduced_gradient, lambda_w * std::abs(gradient) / T_w);
        narrowest = std::min(narrowest, across * h / lambda_w);
        for (int depth = 0; depth < across && depth * h < kKnudsenLayerDepth * lambda_w; ++depth)
          dT[bin(t, depth)] += lambda_w * gradient * knudsen_layer_mean(depth * h / lambda_w, (depth + 1) * h / lambda_w);
      }
    }
  }
  if (narrowest < 2 * kKnudsenLayerDepth)
    return {{"applied", false},
            {"why", fmt::format("the layers of opposite walls overlap: the box is {:.2g} lambda_w wide, less than "
                                "twice their {:g} lambda_w (the layer is that of a wall beside a bulk)",
                                narrowest, kKnudsenLayerDepth)}};
  if (reduced_gradient > kLinearKnudsenLayerLimit)
    return {{"applied", false},
            {"largest_reduced_gradient", reduced_gradient},
            {"why", fmt::format("lambda_w |dT/dn| / T reaches {:.2g} at the thermal walls, beyond the {:g} up to which "
                                "the linear layer is added (measured at 0.003 to 0.007, checked at 0.014)",
                                reduced_gradient, kLinearKnudsenLayerLimit)}};
  int bins = 0;
  double largest = 0;
  for (std::size_t k = 0; k < g.cells(); ++k) {
    if (dT[k] == 0.0 || !(T[k] > 0)) continue;
    const double T_new = T[k] + dT[k];
    ++bins, largest = std::max(largest, std::abs(dT[k]) / T[k]);
    n[k] *= T[k] / T_new;  // the pressure is that of the layer's bin
    T[k] = T_new;
  }
  return {{"applied", true},
          {"walls", walls},
          {"bins", bins},
          {"largest_relative_change", largest},
          {"largest_reduced_gradient", reduced_gradient},
          {"function", "elastic hard disks, measured with the particles (docs/data/knudsen_layer_elastic.csv)"}};
}

}  // namespace zerog::coupling
