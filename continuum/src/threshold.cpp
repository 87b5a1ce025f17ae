#include "zerog/continuum/threshold.hpp"

#include <cmath>

#include <fmt/format.h>

#include "zerog/continuum/flow.hpp"
#include "zerog/continuum/stability.hpp"
#include "zerog/core/errors.hpp"

namespace zerog::continuum {

GrowthSample leading_growth(const Case& c, int nev) {
  GrowthSample sample;
  try {
    const auto problem = FlowProblem::from_case(c);
    const auto grid = problem.grid(c.continuum.grid);
    const auto spectrum = solve_stability(problem, grid, steady_state(problem, c, grid), nev);
    if (spectrum.leading < 0) {
      sample.failure = "no eigenvalue converged apart from the particle-number mode";
      return sample;
    }
    const auto& m = spectrum.modes[static_cast<std::size_t>(spectrum.leading)];
    sample.solved = true, sample.re = m.re, sample.im = m.im, sample.sector = m.sector;
  } catch (const RuntimeFailure& e) {
    sample.failure = e.what();  // no base state here (a fold, or kappa* - mu* <= 0)
  }
  return sample;
}

Onset find_onset(const std::function<Case(double)>& make_case, const std::string& parameter,
                 const std::vector<double>& values, double tolerance, int nev,
                 const std::function<void(const std::string&)>& progress) {
  Onset onset;
  onset.parameter = parameter;
  auto evaluate = [&](double v) {
    auto s = leading_growth(make_case(v), nev);
    s.value = v;
    if (progress)
      progress(s.solved ? fmt::format("{} = {:.6g}: leading Re s = {:+.3e} 1/tau ({})", parameter, v, s.re, s.sector)
                        : fmt::format("{} = {:.6g}: no growth rate ({})", parameter, v, s.failure));
    onset.scan.push_back(s);
    if (s.solved && (!onset.least_stable.solved || s.re > onset.least_stable.re)) onset.least_stable = s;
    return s;
  };
  // The whole scan first (the growth-rate curve is part of the result), then the first
  // stable-to-unstable change bracketed.
  std::vector<GrowthSample> samples;
  std::string stopped;
  for (double v : values) {
    auto s = evaluate(v);
    if (!s.solved) {
      stopped = fmt::format("no growth rate at {} = {:.6g} ({}); scan stopped there", parameter, v, s.failure);
      break;
    }
    samples.push_back(s);
  }
  for (std::size_t k = 1; k < samples.size(); ++k) {
    if (!(samples[k - 1].re <= 0 && samples[k].re > 0)) continue;
    GrowthSample low = samples[k - 1], high = samples[k];
    while (std::abs(high.value - low.value) >= tolerance) {
      const auto mid = evaluate(0.5 * (low.value + high.value));
      if (!mid.solved) {
        onset.status = fmt::format("no growth rate at {} = {:.6g} inside the bracket ({})", parameter, mid.value, mid.failure);
        return onset;
      }
      (mid.re > 0 ? high : low) = mid;
    }
    // The zero of the straight line through the bracket's ends.
    onset.value = low.value + (high.value - low.value) * (-low.re) / (high.re - low.re);
    onset.low = low.value, onset.high = high.value;
    onset.sector = high.sector, onset.frequency = std::abs(high.im);
    onset.status = "threshold";
    return onset;
  }
  if (samples.empty()) onset.status = stopped;
  else if (samples.front().re > 0)
    onset.status = fmt::format("unstable already at {} = {:.6g}, the stable end of the range, and no stable-to-unstable "
                               "change after it", parameter, samples.front().value);
  else
    onset.status = stopped.empty() ? "stable on the whole range" : "stable where the base state exists";
  if (!samples.empty() && !stopped.empty()) onset.status += "; " + stopped;
  return onset;
}

nlohmann::json onset_json(const Onset& onset) {
  auto sample = [](const GrowthSample& s) {
    nlohmann::json j{{"value", s.value}, {"solved", s.solved}};
    if (s.solved) j.update({{"re", s.re}, {"im", s.im}, {"sector", s.sector}});
    else j["failure"] = s.failure;
    return j;
  };
  nlohmann::json scan = nlohmann::json::array();
  for (const auto& s : onset.scan) scan.push_back(sample(s));
  nlohmann::json j{{"parameter", onset.parameter}, {"status", onset.status}, {"scan", scan},
                   {"least_stable", onset.least_stable.solved ? sample(onset.least_stable) : nlohmann::json(nullptr)}};
  if (onset.value) {
    j.update({{"value", *onset.value}, {"low", onset.low}, {"high", onset.high}, {"sector", onset.sector},
              {"frequency", onset.frequency}});
  } else {
    j.update({{"value", nullptr}, {"sector", nullptr}, {"frequency", nullptr}});
  }
  return j;
}

std::vector<double> alpha_w_scan(int steps) {
  std::vector<double> v;
  for (int k = 0; k <= steps; ++k) v.push_back(static_cast<double>(steps - k) / steps);
  return v;
}

}  // namespace zerog::continuum
