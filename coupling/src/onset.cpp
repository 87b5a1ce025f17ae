#include "zerog/coupling/onset.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <tuple>

#include <fmt/format.h>

#include "zerog/core/errors.hpp"
#include "zerog/core/flow_diagnostics.hpp"
#include "zerog/core/output.hpp"
#include "zerog/core/run_identity.hpp"
#include "zerog/core/version.hpp"
#include "zerog/particles/run.hpp"
#include "point_folders.hpp"

namespace zerog::coupling {
namespace fs = std::filesystem;
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeltaChi2 = 4.0;     // the shape intervals: chi^2 within 4 of its minimum
constexpr double kAcceptable = 0.01;   // a fit with p below this is rejected
constexpr double kBetaLow = 0.05, kBetaHigh = 5;          // the thresholdless exponent's range
constexpr double kExponentLow = 0.2, kExponentHigh = 5;   // the power-law threshold's exponent range

/// chi^2 and the best c of A = c g(alpha_w) (linear in c) for one shape.
std::pair<double, double> linear_fit(const AmplitudeData& d, const std::function<double(double)>& g) {
  double gg = 0, ga = 0;
  for (std::size_t k = 0; k < d.value.size(); ++k) {
    const double w = 1 / (d.error[k] * d.error[k]), gk = g(d.alpha_w[k]);
    gg += w * gk * gk, ga += w * gk * d.value[k];
  }
  const double c = gg > 0 ? ga / gg : 0.0;
  double chi2 = 0;
  for (std::size_t k = 0; k < d.value.size(); ++k) {
    const double r = (d.value[k] - c * g(d.alpha_w[k])) / d.error[k];
    chi2 += r * r;
  }
  return {chi2, c};
}

/// Minimises chi^2 over a shape parameter on a grid (then keeps the grid's interval where
/// chi^2 is within kDeltaChi2 of the minimum): robust for the flat, one-dimensional
/// profiles these two-parameter forms have.
FormFit profile_fit(const AmplitudeData& d, const std::string& form, const std::vector<double>& shapes,
                    const std::function<double(double, double)>& g) {
  if (d.value.size() < 3) throw InputError(fmt::format("the {} fit needs at least 3 points with error bars", form));
  std::vector<double> chi2(shapes.size()), c(shapes.size());
  for (std::size_t s = 0; s < shapes.size(); ++s)
    std::tie(chi2[s], c[s]) = linear_fit(d, [&](double x) { return g(x, shapes[s]); });
  const auto best = static_cast<std::size_t>(std::min_element(chi2.begin(), chi2.end()) - chi2.begin());
  FormFit f;
  f.form = form, f.c = c[best], f.shape = shapes[best], f.chi2 = chi2[best];
  f.shape_low = f.shape_high = f.shape;
  for (std::size_t s = 0; s < shapes.size(); ++s)
    if (chi2[s] <= chi2[best] + kDeltaChi2) f.shape_low = std::min(f.shape_low, shapes[s]), f.shape_high = std::max(f.shape_high, shapes[s]);
  f.dof = static_cast<int>(d.value.size()) - 2;
  f.p_value = chi2_survival(f.chi2, f.dof);
  return f;
}

nlohmann::json fit_json(const FormFit& f) {
  const char* shape = f.form == "thresholdless" ? "beta" : "alpha_w_th";
  nlohmann::json j = {{"form", f.form}, {"c", f.c}, {shape, f.shape}, {std::string(shape) + "_low", f.shape_low},
                      {std::string(shape) + "_high", f.shape_high}, {"chi2", f.chi2}, {"dof", f.dof}, {"p_value", f.p_value}};
  if (f.form == "power-law threshold") j["gamma"] = f.exponent;
  return j;
}

}  // namespace

double chi2_survival(double chi2, int dof) {
  if (dof <= 0) return kNaN;
  const double a = 0.5 * dof, x = 0.5 * chi2;
  if (x <= 0) return 1.0;
  const double log_prefactor = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1) {  // series for P(a, x)
    double term = 1 / a, sum = term;
    for (int n = 1; n < 1000 && std::abs(term) > 1e-16 * std::abs(sum); ++n) term *= x / (a + n), sum += term;
    return std::clamp(1 - sum * std::exp(log_prefactor), 0.0, 1.0);
  }
  // Continued fraction for Q(a, x) (modified Lentz).
  const double tiny = 1e-300;
  double b = x + 1 - a, cf = 1 / tiny, d = 1 / b, h = d;
  for (int n = 1; n < 1000; ++n) {
    const double an = -n * (n - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    cf = b + an / cf;
    if (std::abs(cf) < tiny) cf = tiny;
    d = 1 / d;
    const double step = d * cf;
    h *= step;
    if (std::abs(step - 1) < 1e-16) break;
  }
  return std::clamp(std::exp(log_prefactor) * h, 0.0, 1.0);
}

double form_value(const FormFit& f, double x) {
  if (f.form == "thresholdless") return f.c * std::pow(std::max(0.0, 1 - x * x), f.shape);
  if (f.form == "bifurcation") return f.c * std::sqrt(std::max(0.0, f.shape - x));
  return f.c * std::pow(std::max(0.0, f.shape - x), f.exponent);
}

std::size_t most_discriminating_point(const AmplitudeData& curve, const std::vector<int>& replicas, double fit_min,
                                      std::vector<double>* gains) {
  if (replicas.size() != curve.alpha_w.size())
    throw InputError(fmt::format("{} replica counts for {} points", replicas.size(), curve.alpha_w.size()));
  AmplitudeData fitted;
  for (std::size_t k = 0; k < curve.alpha_w.size(); ++k)
    if (curve.alpha_w[k] >= fit_min)
      fitted.alpha_w.push_back(curve.alpha_w[k]), fitted.value.push_back(curve.value[k]), fitted.error.push_back(curve.error[k]);
  std::vector<double> g(curve.alpha_w.size(), 0.0);
  std::size_t best = 0;
  if (fitted.alpha_w.size() < 4) {  // no power-law fit to tell apart: the largest variance a replica removes
    for (std::size_t k = 0; k < curve.alpha_w.size(); ++k) {
      g[k] = curve.error[k] * curve.error[k] / (std::max(1, replicas[k]) + 1);
      if (g[k] > g[best]) best = k;
    }
    if (gains) *gains = g;
    return best;
  }
  const FormFit t = fit_thresholdless(fitted), p = fit_power_threshold(fitted);
  for (std::size_t k = 0; k < curve.alpha_w.size(); ++k) {
    if (curve.alpha_w[k] < fit_min) continue;
    const double difference = (form_value(t, curve.alpha_w[k]) - form_value(p, curve.alpha_w[k])) / curve.error[k];
    g[k] = difference * difference / std::max(1, replicas[k]);
    if (g[k] > g[best] || curve.alpha_w[best] < fit_min) best = k;
  }
  if (gains) *gains = g;
  return best;
}

namespace {

std::size_t target_index(const AmplitudeData& curve, const AdaptiveTarget& target) {
  for (std::size_t k = 0; k < curve.alpha_w.size(); ++k)
    if (std::abs(curve.alpha_w[k] - target.alpha_w) < 1e-9) return k;
  throw InputError(fmt::format("the adaptive target alpha_w = {:g} is not a point of the curve", target.alpha_w));
}

}  // namespace

bool target_met(const AmplitudeData& curve, const AdaptiveTarget& target) {
  const std::size_t k = target_index(curve, target);
  return curve.error[k] <= target.fraction * std::abs(curve.value[k]);
}

std::vector<std::size_t> next_replicas(const AmplitudeData& curve, std::vector<int> replicas, double fit_min,
                                       const AdaptiveTarget& target, int count) {
  std::vector<std::size_t> chosen;
  AmplitudeData expected = curve;  // the errors the chosen replicas would give
  const auto add = [&](std::size_t k) {
    expected.error[k] *= std::sqrt(static_cast<double>(replicas[k]) / (replicas[k] + 1));
    ++replicas[k];
    chosen.push_back(k);
  };
  if (count > 0 && !target_met(curve, target)) add(target_index(curve, target));
  while (static_cast<int>(chosen.size()) < count) add(most_discriminating_point(expected, replicas, fit_min));
  return chosen;
}

FormFit fit_thresholdless(const AmplitudeData& d) {
  std::vector<double> betas;
  for (int k = 0; k <= 2000; ++k) betas.push_back(kBetaLow * std::pow(kBetaHigh / kBetaLow, k / 2000.0));
  return profile_fit(d, "thresholdless", betas, [](double x, double beta) { return std::pow(std::max(0.0, 1 - x * x), beta); });
}

FormFit fit_bifurcation(const AmplitudeData& d) {
  const double low = *std::min_element(d.alpha_w.begin(), d.alpha_w.end());
  std::vector<double> thresholds;
  for (int k = 0; k <= 4000; ++k) thresholds.push_back(low + (1 - low) * k / 4000.0);
  return profile_fit(d, "bifurcation", thresholds, [](double x, double th) { return std::sqrt(std::max(0.0, th - x)); });
}

FormFit fit_power_threshold(const AmplitudeData& d) {
  if (d.value.size() < 4) throw InputError("the power-law threshold fit needs at least 4 points with error bars");
  const double low = *std::min_element(d.alpha_w.begin(), d.alpha_w.end());
  std::vector<double> thresholds, exponents;
  for (int k = 0; k <= 600; ++k) thresholds.push_back(low + (1 - low) * k / 600.0);
  for (int k = 0; k <= 200; ++k) exponents.push_back(kExponentLow * std::pow(kExponentHigh / kExponentLow, k / 200.0));
  // chi^2 profiled over the exponent at each threshold (and c solved for).
  FormFit f;
  f.form = "power-law threshold";
  f.chi2 = std::numeric_limits<double>::infinity();
  std::vector<double> profile(thresholds.size(), std::numeric_limits<double>::infinity());
  for (std::size_t t = 0; t < thresholds.size(); ++t)
    for (double gamma : exponents) {
      const auto [chi2, c] = linear_fit(d, [&](double x) { return std::pow(std::max(0.0, thresholds[t] - x), gamma); });
      profile[t] = std::min(profile[t], chi2);
      if (chi2 < f.chi2) f.chi2 = chi2, f.c = c, f.shape = thresholds[t], f.exponent = gamma;
    }
  f.shape_low = f.shape_high = f.shape;
  for (std::size_t t = 0; t < thresholds.size(); ++t)
    if (profile[t] <= f.chi2 + kDeltaChi2) f.shape_low = std::min(f.shape_low, thresholds[t]), f.shape_high = std::max(f.shape_high, thresholds[t]);
  f.dof = static_cast<int>(d.value.size()) - 3;
  f.p_value = chi2_survival(f.chi2, f.dof);
  return f;
}

FormVerdict choose_form(const AmplitudeData& d, const FormFit& thresholdless, const FormFit& bifurcation,
                        const FormFit& power) {
  // Is there a flow at all: the most significant point of the fit range, above 3 error bars.
  std::size_t strongest = 0;
  for (std::size_t k = 1; k < d.alpha_w.size(); ++k)
    if (std::abs(d.value[k]) / d.error[k] > std::abs(d.value[strongest]) / d.error[strongest]) strongest = k;
  const bool resolved = std::abs(d.value[strongest]) > 3 * d.error[strongest];
  // A best exponent at the end of its range means the form does not describe the curve.
  const bool beta_inside = thresholdless.shape > kBetaLow * 1.001 && thresholdless.shape < kBetaHigh * 0.999;
  const bool thresholdless_fits = thresholdless.p_value >= kAcceptable && beta_inside;
  const bool threshold_needed = power.shape_high < 1 - 1e-12;
  auto square_root = [&] {
    return bifurcation.p_value >= kAcceptable
               ? fmt::format("the square-root bifurcation fits (alpha_w_th = {:.4g} [{:.4g}, {:.4g}], chi2 {:.3g}, p = {:.3g})",
                             bifurcation.shape, bifurcation.shape_low, bifurcation.shape_high, bifurcation.chi2,
                             bifurcation.p_value)
               : fmt::format("the square-root bifurcation fails (chi2 {:.3g}, p = {:.3g})", bifurcation.chi2, bifurcation.p_value);
  };
  auto thresholdless_text = [&] {
    return fmt::format("the thresholdless form {} (beta = {:.3g} [{:.3g}, {:.3g}], chi2 {:.3g}, p = {:.3g})",
                       thresholdless_fits ? "fits" : (beta_inside ? "fails" : "fails (beta at the end of its range)"),
                       thresholdless.shape, thresholdless.shape_low, thresholdless.shape_high, thresholdless.chi2,
                       thresholdless.p_value);
  };
  const std::string flow = fmt::format("the flow is resolved (A = {:.3g} +- {:.2g} at alpha_w = {:g})",
                                       d.value[strongest], d.error[strongest], d.alpha_w[strongest]);
  const std::string power_text =
      fmt::format("A = c (alpha_w_th - alpha_w)^gamma gives alpha_w_th = {:.4g} [{:.4g}, {:.4g}], gamma = {:.3g} (chi2 {:.3g} "
                  "for {} dof, p = {:.3g})", power.shape, power.shape_low, power.shape_high, power.exponent, power.chi2,
                  power.dof, power.p_value);
  if (resolved && power.p_value >= kAcceptable && threshold_needed)
    return {"threshold", fmt::format("a threshold is needed: {}, below 1; {}; {}; {}", power_text, square_root(),
                                     thresholdless_text(), flow)};
  if (resolved && thresholdless_fits && !threshold_needed)
    return {"no threshold", fmt::format("{}; no threshold is needed: {}, an interval that reaches 1; {}; {}",
                                        thresholdless_text(), power_text, square_root(), flow)};
  std::vector<std::string> why;
  if (!resolved) why.push_back("no amplitude of the fit range exceeds 3 error bars");
  if (power.p_value < kAcceptable) why.push_back(fmt::format("even a power-law threshold fails (p = {:.3g})", power.p_value));
  if (!threshold_needed && !thresholdless_fits) why.push_back(thresholdless_text());
  if (why.empty()) why.push_back("neither form is preferred");
  std::string reason = why.front();
  for (std::size_t k = 1; k < why.size(); ++k) reason += "; " + why[k];
  return {"undecided", reason};
}

nlohmann::json fit_amplitude_curve(const AmplitudeData& all, double fit_min) {
  AmplitudeData d;
  for (std::size_t k = 0; k < all.alpha_w.size(); ++k)
    if (all.alpha_w[k] >= fit_min && std::isfinite(all.value[k]) && std::isfinite(all.error[k]) && all.error[k] > 0)
      d.alpha_w.push_back(all.alpha_w[k]), d.value.push_back(all.value[k]), d.error.push_back(all.error[k]);
  nlohmann::json entry = {{"points", d.alpha_w.size()}, {"fit_min", fit_min}};
  if (d.alpha_w.size() < 3) {
    entry["verdict"] = "undecided";
    entry["reason"] = fmt::format("{} points with error bars at alpha_w >= {:g}: a fit needs 3", d.alpha_w.size(), fit_min);
    return entry;
  }
  const FormFit t = fit_thresholdless(d), b = fit_bifurcation(d);
  if (d.alpha_w.size() < 4) {
    entry.update({{"thresholdless", fit_json(t)}, {"bifurcation", fit_json(b)}, {"verdict", "undecided"},
                  {"reason", fmt::format("{} points with error bars at alpha_w >= {:g}: the power-law threshold needs 4",
                                         d.alpha_w.size(), fit_min)}});
    return entry;
  }
  const FormFit g = fit_power_threshold(d);
  const FormVerdict v = choose_form(d, t, b, g);
  entry.update({{"thresholdless", fit_json(t)}, {"bifurcation", fit_json(b)}, {"power_threshold", fit_json(g)},
                {"verdict", v.verdict}, {"reason", v.reason}});
  return entry;
}

Case onset_point_case(const OnsetPlan& plan, double alpha_w) {
  auto overrides = plan.overrides;
  overrides.push_back({"physics.alpha_w", fmt::format("{}", alpha_w)});
  return load_case(plan.case_file, overrides);
}

fs::path onset_point_folder(const fs::path& out, double alpha_w) { return out / fmt::format("alphaw{:g}", alpha_w); }

namespace {

/// What a point folder was made for (PointFolders::recorded_identity), or, for folders from
/// before the records with only finished replicas, what replica 0 of theirs was made for.
nlohmann::json recorded_identity(const fs::path& folder, int replicas) {
  if (auto found = PointFolders::recorded_identity(folder); !found.is_null()) return found;
  std::error_code ec;
  for (int r = 0; r < replicas; ++r) {
    const fs::path summary = particles::replica_folder(folder, r) / "summary.json";
    if (!fs::exists(summary, ec)) continue;
    try {
      auto found = particle_run_identity(read_json(summary).at("parameters"));
      found["particles"]["seed"] = found["particles"]["seed"].get<std::uint64_t>() - static_cast<std::uint64_t>(r);
      return found;  // with the point's seed: replica r runs with seed + r
    } catch (const std::exception&) {
      return {{"record", fmt::format("replica {} summary unreadable", r)}};
    }
  }
  return nullptr;
}

}  // namespace

void reconcile_onset_points(const OnsetPlan& plan, const fs::path& out, bool rerun_changed) {
  std::map<fs::path, double> folders;
  for (double aw : plan.alpha_w)  // folder names keep 6 significant digits: closer values would share one
    if (const auto [other, added] = folders.emplace(onset_point_folder(out, aw), aw); !added)
      throw InputError(fmt::format("--alpha-w: {} and {} would share the folder {}: accepted values that differ in "
                                   "their first 6 significant digits", other->second, aw, other->first.string()));
  PointFolders points("onset", out, rerun_changed);
  for (std::size_t k = 0; k < plan.alpha_w.size(); ++k) {
    const double aw = plan.alpha_w[k];
    const int replicas = plan.replicas_of(k);
    const fs::path folder = onset_point_folder(out, aw);
    if (!points.take(folder, folder.string(), recorded_identity(folder, replicas), onset_point_case(plan, aw).parameters))
      continue;
    // A combined result of another number of replicas is recombined; the replicas are kept.
    std::error_code ec;
    if (!fs::exists(folder / "summary.json", ec)) continue;
    int combined = -1;
    try {
      combined = read_json(folder / "summary.json").value("replicas", -1);
    } catch (const InputError&) {
    }
    if (combined == replicas) continue;
    fmt::print(stderr, "zerog onset: {} combined {} replicas, {} are asked: recombining\n", folder.string(), combined,
               replicas);
    fs::remove(folder / "summary.json", ec);
    fs::remove(folder / "fields.h5", ec);
    fs::remove(folder / "fields.xmf", ec);
  }
  points.finish();
}

void run_onset_points(const OnsetPlan& plan, const fs::path& out, bool overwrite, int rank, int ranks, bool progress) {
  const auto start = std::chrono::steady_clock::now();
  int ran = 0;  // points run by this call (those finished before are not in the rate)
  std::size_t to_run = 0;
  for (std::size_t k = 0; k < plan.alpha_w.size(); ++k) {
    const fs::path folder = onset_point_folder(out, plan.alpha_w[k]);
    std::error_code ec;
    to_run += overwrite || !(fs::exists(folder / "summary.json", ec) || fs::exists(folder / kFailedRecord, ec));
  }
  // After each point: how many are done, the time so far and the time left at this rate.
  auto report = [&](double alpha_w) {
    if (!progress) return;
    ++ran;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    fmt::print(stderr, "zerog onset: rank {}: alpha_w = {:g} done, {} of {} points to run | {:.0f} s | ETA {:.0f} s\n",
               rank, alpha_w, ran, to_run, elapsed, elapsed / ran * static_cast<double>(to_run - ran));
  };
  int offset = 0;  // replica r of point k on rank (offset_k + r) % ranks: the replicas of all points spread evenly
  for (std::size_t k = 0; k < plan.alpha_w.size(); offset += plan.replicas_of(k), ++k) {
    const fs::path folder = onset_point_folder(out, plan.alpha_w[k]);
    const int replicas = plan.replicas_of(k);
    std::error_code ec;
    if (overwrite) fs::remove(folder / kFailedRecord, ec);
    // Combined already, or failed (inelastic collapse, ...): reported, not rerun.
    if (!overwrite && (fs::exists(folder / "summary.json", ec) || fs::exists(folder / kFailedRecord, ec))) continue;
    const Case c = onset_point_case(plan, plan.alpha_w[k]);
    if (progress)
      fmt::print(stderr, "zerog onset: rank {}: point {} of {}: alpha_w = {:g}\n", rank, k + 1, plan.alpha_w.size(),
                 plan.alpha_w[k]);
    const particles::RunOptions options{folder, overwrite, progress};
    try {
      try {
        particles::run_replicas(c, replicas, options, rank, ranks, offset);
      } catch (const DamagedCheckpoint& e) {
        // This rank's replicas of the point that are not finished intact start again (the
        // damaged one among them); the others are kept.
        fmt::print(stderr, "zerog onset: rank {}: alpha_w = {:g}: {}; that replica starts again\n", rank,
                   plan.alpha_w[k], e.what());
        for (int r = 0; r < replicas; ++r) {
          if ((offset + r) % ranks != rank) continue;
          const fs::path replica = particles::replica_folder(folder, r);
          bool intact = false;
          try {
            intact = particles::replica_finished(replica, particles::replica_case(c, r));
          } catch (const DamagedCheckpoint&) {
          }
          if (!intact) fs::remove_all(replica, ec);
        }
        particles::run_replicas(c, replicas, options, rank, ranks, offset);
      }
    } catch (const RuntimeFailure& e) {
      if (std::string(e.what()).find("interrupted by signal") != std::string::npos) throw;
      write_json_atomically(folder / kFailedRecord, {{"failure", e.what()}, {"parameters", c.parameters}});
      if (progress) fmt::print(stderr, "zerog onset: rank {}: alpha_w = {:g} failed: {}\n", rank, plan.alpha_w[k], e.what());
    }
    report(plan.alpha_w[k]);
  }
}

nlohmann::json aggregate_onset(const OnsetPlan& plan, const fs::path& out) {
  const auto& patterns = flow_patterns();
  std::vector<AmplitudeData> data(patterns.size());
  nlohmann::json points = nlohmann::json::array();
  for (std::size_t k = 0; k < plan.alpha_w.size(); ++k) {
    const double aw = plan.alpha_w[k];
    const fs::path folder = onset_point_folder(out, aw);
    const Case c = onset_point_case(plan, aw);
    std::error_code ec;
    if (fs::exists(folder / kFailedRecord, ec)) {
      points.push_back({{"alpha_w", aw}, {"folder", folder.string()}, {"failure", read_json(folder / kFailedRecord)["failure"]}});
      continue;
    }
    const auto s = fs::exists(folder / "summary.json", ec) ? read_json(folder / "summary.json")
                                                           : particles::combine_replicas(c, plan.replicas_of(k), {folder});
    if (!s.contains("amplitudes"))
      throw RuntimeFailure(fmt::format("{}: no fields (the sample phase is too short for error bars)", folder.string()));
    nlohmann::json point = {{"alpha_w", aw}, {"folder", folder.string()}, {"replicas", plan.replicas_of(k)},
                            {"amplitudes", s["amplitudes"]},
                            {"u_max", s["u_max"]}, {"u_max_err", s["u_max_err"]},
                            {"mean_abs_vorticity", s["mean_abs_vorticity"]},
                            {"mean_abs_vorticity_err", s["mean_abs_vorticity_err"]}, {"n_cells", s["n_cells"]},
                            {"n_flow_centers", s["n_flow_centers"]}, {"steady_state", s["steady_state"]},
                            {"error_bars_reliable", s["error_bars_reliable"]}, {"collisions", s["collisions"]},
                            {"wall_seconds", s["wall_seconds"]}, {"amplitude_spread", s.value("amplitude_spread", nlohmann::json())}};
    for (std::size_t a = 0; a < patterns.size(); ++a) {
      const auto& amplitude = s["amplitudes"][a];
      const double value = amplitude["value"].get<double>();
      const double error = amplitude["error"].is_number() ? amplitude["error"].get<double>() : kNaN;
      point["amplitudes"][a]["min_detectable"] = 2 * error;
      data[a].alpha_w.push_back(aw), data[a].value.push_back(value), data[a].error.push_back(error);
    }
    points.push_back(point);
  }
  nlohmann::json fits = nlohmann::json::array();
  std::ostringstream md;
  const Case base = onset_point_case(plan, plan.alpha_w.front());
  md << fmt::format("# Amplitude curve: {} (L = {:g} lambda, alpha = {:g}), {}\n\n", plan.case_file,
                    base.derived.L_over_lambda, base.physics.alpha,
                    plan.replicas_at.empty() ? fmt::format("{} replicas a point", plan.replicas)
                                             : std::string("replicas per point as the adaptive onset gave them (onset.json)"));
  md << "| alpha_w |";
  for (const auto& p : patterns) md << " A " << p.name << " |";
  md << " u_max | mean abs(vorticity) | cells | steady | collisions | wall s |\n|---|";
  for (std::size_t a = 0; a < patterns.size(); ++a) md << "---|";
  md << "---|---|---|---|---|---|\n";
  for (const auto& p : points) {
    md << fmt::format("| {:g} |", p["alpha_w"].get<double>());
    if (p.contains("failure")) {
      md << fmt::format(" failed: {} |\n", p["failure"].get<std::string>());
      continue;
    }
    for (const auto& a : p["amplitudes"])
      md << fmt::format(" {:.4g} ± {:.2g} |", a["value"].get<double>(), a["error"].is_number() ? a["error"].get<double>() : kNaN);
    md << fmt::format(" {:.4g} ± {:.2g} | {:.4g} ± {:.2g} | {} | {} | {:.3g} | {:.0f} |\n", p["u_max"].get<double>(),
                      p["u_max_err"].get<double>(), p["mean_abs_vorticity"].get<double>(),
                      p["mean_abs_vorticity_err"].get<double>(), p["n_cells"].get<int>(),
                      p["steady_state"].get<bool>() ? "yes" : "NO", p["collisions"].get<double>(),
                      p["wall_seconds"].get<double>());
  }
  md << fmt::format("\nFits over alpha_w >= {:g} (intervals: chi2 within {:g} of its minimum):\n\n", plan.fit_min, kDeltaChi2);
  md << "| pattern | thresholdless c, beta [interval] | chi2/dof, p | bifurcation c, alpha_w_th [interval] | chi2/dof, p | verdict |\n"
        "|---|---|---|---|---|---|\n";
  for (std::size_t a = 0; a < patterns.size(); ++a) {
    nlohmann::json entry = fit_amplitude_curve(data[a], plan.fit_min);
    entry["pattern"] = patterns[a].name;
    if (!entry.contains("thresholdless")) {
      md << fmt::format("| {} | - | - | - | - | undecided: {} |\n", patterns[a].name, entry["reason"].get<std::string>());
    } else {
      const auto& t = entry["thresholdless"];
      const auto& b = entry["bifurcation"];
      md << fmt::format("| {} | {:.4g}, {:.3g} [{:.3g}, {:.3g}] | {:.3g}/{}, {:.3g} | {:.4g}, {:.4g} [{:.4g}, {:.4g}] | {:.3g}/{}, {:.3g} | {}: {} |\n",
                        patterns[a].name, t["c"].get<double>(), t["beta"].get<double>(), t["beta_low"].get<double>(),
                        t["beta_high"].get<double>(), t["chi2"].get<double>(), t["dof"].get<int>(), t["p_value"].get<double>(),
                        b["c"].get<double>(), b["alpha_w_th"].get<double>(), b["alpha_w_th_low"].get<double>(),
                        b["alpha_w_th_high"].get<double>(), b["chi2"].get<double>(), b["dof"].get<int>(),
                        b["p_value"].get<double>(), entry["verdict"].get<std::string>(), entry["reason"].get<std::string>());
    }
    fits.push_back(entry);
  }
  const nlohmann::json result = {
      {"command", "onset"}, {"zerog_version", version()}, {"case", plan.case_file},
      {"parameters", base.parameters}, {"L_over_lambda", base.derived.L_over_lambda}, {"alpha", base.physics.alpha},
      {"replicas", plan.replicas}, {"replicas_at", plan.replicas_at}, {"fit_min", plan.fit_min},
      {"forms", {{"thresholdless", "A = c (1 - alpha_w^2)^beta"},
                 {"bifurcation", "A = c (alpha_w_th - alpha_w)^(1/2) below alpha_w_th, 0 above"}}},
      {"points", points}, {"fits", fits}};
  write_json_atomically(out / "onset.json", result);
  write_text_atomically(out / "onset.md", md.str());
  return result;
}

}  // namespace zerog::coupling
