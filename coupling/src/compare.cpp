#include "zerog/coupling/compare.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

#include "zerog/core/errors.hpp"
#include "zerog/coupling/knudsen_layer.hpp"

namespace zerog::coupling {
namespace {

constexpr const char* kRegions[5] = {"bulk", "left", "right", "bottom", "top"};

/// Whether bin (i, j) lies in each region, in the order of kRegions.
std::array<bool, 5> regions_of(const FieldGrid& g, int i, int j) {
  return {g.in_bulk(i, j), i == 0, i == g.nx - 1, j == 0, j == g.ny - 1};
}

void check_same_bins(const FieldGrid& g, const FieldGrid& h) {
  if (g.nx != h.nx || g.ny != h.ny || std::abs(g.Lx_sigma - h.Lx_sigma) > 1e-9 * g.Lx_sigma ||
      std::abs(g.Ly_sigma - h.Ly_sigma) > 1e-9 * g.Ly_sigma)
    throw InputError(
        fmt::format("the particle grid ({} x {}, L = {:.6g} sigma) and the continuum grid ({} x {}, "
                    "L = {:.6g} sigma) differ: compare on the same bins (basestate_bins.h5, flow_bins.h5)",
                    g.nx, g.ny, g.Lx_sigma, h.nx, h.ny, h.Lx_sigma));
}

const Field& field_of(const FieldSet& set, const std::string& name, const char* side) {
  const Field* f = set.find(name);
  if (!f) throw InputError(fmt::format("field '{}' is missing from the {} fields", name, side));
  return *f;
}

}  // namespace

std::vector<FieldComparison> compare_fields(const FieldSet& particles, const FieldSet& continuum,
                                            const std::vector<std::string>& fields) {
  const auto& g = particles.grid;
  check_same_bins(g, continuum.grid);
  std::vector<FieldComparison> out;
  for (const auto& name : fields) {
    const Field* p = &field_of(particles, name, "particle");
    const Field* c = &field_of(continuum, name, "continuum");
    if (p->error.empty()) throw InputError(fmt::format("the particle field '{}' has no standard errors", name));
    struct Accumulator {
      int bins = 0;
      double sum = 0, sum_err2 = 0, max_abs = 0;
    };
    // Regions: bulk, then the wall layers left, right, bottom, top.
    Accumulator regions[5];
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t k = g.index(i, j);
        if (!(c->value[k] != 0.0) || !std::isfinite(p->value[k])) continue;
        const double d = (p->value[k] - c->value[k]) / c->value[k], e = p->error[k] / std::abs(c->value[k]);
        const auto in = regions_of(g, i, j);
        for (int r = 0; r < 5; ++r)
          if (in[r]) {
            auto& a = regions[r];
            ++a.bins, a.sum += d, a.sum_err2 += e * e, a.max_abs = std::max(a.max_abs, std::abs(d));
          }
      }
    FieldComparison f{name, {}};
    for (int r = 0; r < 5; ++r) {
      const auto& a = regions[r];
      if (a.bins == 0) {
        f.regions.push_back({kRegions[r], 0, std::nan(""), std::nan(""), std::nan("")});
        continue;
      }
      // Bin errors are treated as independent (the jackknife gives each bin's own error).
      f.regions.push_back({kRegions[r], a.bins, a.sum / a.bins, std::sqrt(a.sum_err2) / a.bins, a.max_abs});
    }
    out.push_back(std::move(f));
  }
  return out;
}

nlohmann::json to_json(const std::vector<FieldComparison>& comparisons) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& f : comparisons) {
    nlohmann::json regions = nlohmann::json::object();
    for (const auto& r : f.regions)
      regions[r.region] = {
          {"bins", r.bins}, {"relative_difference", r.mean}, {"error", r.error}, {"max_abs", r.max_abs}};
    j[f.field] = regions;
  }
  return j;
}

std::string markdown_report(const std::vector<FieldComparison>& comparisons, const nlohmann::json& context,
                            const nlohmann::json& flow, const nlohmann::json& structure) {
  const bool steady_flow = !flow.is_null();
  std::string text = steady_flow ? "# Particles against the continuum steady flow\n\n"
                                 : "# Particles against the continuum base state\n\n";
  text += fmt::format(
      "Particle run `{}`, {} `{}` ({}); L = {:.4g} lambda, Knudsen number {:.4g}, alpha = {}, "
      "alpha_w = {}.\n\n",
      context.value("particles", ""), steady_flow ? "flow" : "base state", context.value("continuum", ""),
      context.value("model_label", "Navier-Stokes, fixed walls"), context.value("L_over_lambda", 0.0), context.value("knudsen", 0.0),
      context.value("alpha", 0.0), context.value("alpha_w", 0.0));
  if (const auto mismatch = context.value("mismatch", nlohmann::json::array()); !mismatch.empty()) {
    text += "**Not the same physics** (compared with --allow-mismatch):";
    for (const auto& m : mismatch)
      text += fmt::format(" {} = {:g} in the particle run, {:g} in the continuum;", m.value("key", ""),
                          m.value("particles", 0.0), m.value("continuum", 0.0));
    text += " the differences below include theirs.\n\n";
  }
  if (const auto layer = context.value("knudsen_layer", nlohmann::json::object()); layer.value("applied", false)) {
    std::vector<std::string> walls = layer.value("walls", std::vector<std::string>{});
    text += fmt::format(
        "Knudsen layer: the continuum's T and n in the {} bins within {:g} local mean free paths of the thermal walls "
        "({}) include the Knudsen layer of elastic hard disks measured with the particles (Sone's slip-flow theory; "
        "at most {:.2g} % of T), so that wall bins compare like with like; `--no-knudsen-layer` compares the fields "
        "as solved.\n\n",
        layer.value("bins", 0), kKnudsenLayerDepth, fmt::join(walls, ", "), 100 * layer.value("largest_relative_change", 0.0));
  } else if (layer.contains("why")) {
    text += fmt::format("Knudsen layer: not added ({}).\n\n", layer.value("why", ""));
  }
  text +=
      "Relative difference (particle - continuum) / continuum, mean over the bins of each region, with its "
      "standard error from the particle error bars (bulk: bins more than one mean free path, or a quarter "
      "of the box if that is less, from every wall; wall layers: the bins along each wall).\n\n";
  text += "| field | region | bins | relative difference | error | agree within 3 errors | largest bin |\n";
  text += "|---|---|---|---|---|---|---|\n";
  std::vector<std::string> disagree;
  for (const auto& f : comparisons)
    for (const auto& r : f.regions) {
      if (r.bins == 0) continue;
      const bool agree = std::abs(r.mean) <= 3 * r.error;
      text += fmt::format("| {} | {} | {} | {:+.4f} | {:.4f} | {} | {:.4f} |\n", f.field, r.region, r.bins, r.mean,
                          r.error, agree ? "yes" : "no", r.max_abs);
      if (!agree)
        disagree.push_back(fmt::format("{} {} ({:+.1f} %)", f.field,
                                       r.region == "bulk" ? "in the bulk" : "along the " + r.region + " wall",
                                       100 * r.mean));
    }
  text += "\n";
  text += disagree.empty()
              ? "Particles and continuum agree within 3 standard errors everywhere.\n"
              : "They disagree (beyond 3 standard errors) for: " + fmt::format("{}", fmt::join(disagree, "; ")) + ".\n";
  text +=
      "\nParticle n counts disk centres per bin area: the bins along a wall lose the sigma/2 strip that "
      "centres cannot enter (a relative (sigma/2)/bin deficit there).\n";
  if (steady_flow) {
    text +=
        "\n## The flow\n\nMeans over each region's bins (particles with their standard error), the rms of "
        "each over the region, the rms of the difference, and the rms of the particle errors (what noise alone "
        "gives the rms difference). (P_yy - P_xx) / p with p = (P_xx + P_yy) / 2.\n\n";
    text +=
        "| field | region | bins | particles | error | continuum | rms particles | rms continuum | rms difference | "
        "rms noise |\n|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& [field, regions] : flow.items())
      for (const auto& [region, r] : regions.items())
        text += fmt::format("| {} | {} | {} | {:+.3e} | {:.1e} | {:+.3e} | {:.3e} | {:.3e} | {:.3e} | {:.1e} |\n",
                            field, region, r["bins"].get<int>(), r["particles"].get<double>(),
                            r["particles_error"].get<double>(), r["continuum"].get<double>(),
                            r["particles_rms"].get<double>(), r["continuum_rms"].get<double>(),
                            r["difference_rms"].get<double>(), r["noise_rms"].get<double>());
    text += "\n## Convective structure on the particle bins\n\n| | particles | continuum |\n|---|---|---|\n";
    auto side = [&](const char* key) { return structure[key]; };
    auto cell_list = [](const nlohmann::json& cells) {
      std::vector<std::string> items;
      for (const auto& c : cells)
        items.push_back(fmt::format("({:.2f}, {:.2f}) {}", c["x"].get<double>(), c["y"].get<double>(),
                                    c["sign"].get<int>() > 0 ? "+" : "-"));
      return items.empty() ? std::string("none") : fmt::format("{}", fmt::join(items, ", "));
    };
    auto centre_list = [](const nlohmann::json& centres) {
      std::vector<std::string> items;
      for (const auto& c : centres)
        items.push_back(fmt::format("({:.2f}, {:.2f})", c["x"].get<double>(), c["y"].get<double>()));
      return items.empty() ? std::string("none") : fmt::format("{}", fmt::join(items, ", "));
    };
    const auto& p = side("particles");
    const auto& c = side("continuum");
    text += fmt::format("| u_max (sqrt(T0/m)) | {:.4g} +- {:.2g} | {:.4g} |\n", p["u_max"].get<double>(),
                        p.value("u_max_err", 0.0), c["u_max"].get<double>());
    // null where the bins cannot resolve the pattern (a single column or row of bins)
    auto number = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : std::nan(""); };
    for (const auto& pa : p["amplitudes"])
      for (const auto& ca : c["amplitudes"])
        if (pa["name"] == ca["name"])
          text += fmt::format("| amplitude {} (sqrt(T0/m); > 0: lower-left cell clockwise) | {:.4g} +- {:.2g} | {:.4g} |\n",
                              pa["name"].get<std::string>(), number(pa["value"]), number(pa["error"]),
                              number(ca["value"]));
    text += fmt::format("| cells (x, y in lambda; + counter-clockwise) | {}: {} | {}: {} |\n", p["n_cells"].get<int>(),
                        cell_list(p["cells"]), c["n_cells"].get<int>(), cell_list(c["cells"]));
    text += fmt::format("| flow centres | {}: {} | {}: {} |\n", p["n_flow_centers"].get<int>(),
                        centre_list(p["flow_centers"]), c["n_flow_centers"].get<int>(), centre_list(c["flow_centers"]));
    auto sense = [](const nlohmann::json& s) {
      return s.is_null()        ? std::string("not resolved")
             : s.get<int>() > 0 ? std::string("counter-clockwise")
                                : std::string("clockwise");
    };
    const std::string pattern = structure.contains("sense_pattern") && structure["sense_pattern"].is_string()
                                    ? fmt::format("the sign of the {} amplitude", structure["sense_pattern"].get<std::string>())
                                    : std::string("no amplitude resolved by the particles");
    text += fmt::format("| lower-left cell turns ({}) | {} | {} |\n\n", pattern, sense(p["lower_left_sign"]),
                        sense(c["lower_left_sign"]));
    if (!p["lower_left_sign"].is_null() && !c["lower_left_sign"].is_null())
      text += p["lower_left_sign"] == c["lower_left_sign"] ? "Both turn the same way.\n"
                                                           : "The continuum flow turns the other way.\n";
  }
  text += steady_flow ? "\n![profiles](plots/flow_vs_particles.png)\n"
                      : "\n![profiles](plots/basestate_vs_particles.png)\n";
  return text;
}

std::vector<FlowFieldComparison> compare_flow_fields(const FieldSet& particles, const FieldSet& continuum) {
  const auto& g = particles.grid;
  check_same_bins(g, continuum.grid);
  // Each field per bin, with the particle error: u directly, (P_yy - P_xx) / p from the
  // pressure tensor (errors of P_xx and P_yy combined as independent).
  struct Values {
    std::vector<double> particles, error, continuum;
  };
  auto velocity = [&](const char* name) {
    const Field& p = field_of(particles, name, "particle");
    return Values{p.value, p.error.empty() ? std::vector<double>(p.value.size(), 0.0) : p.error,
                  field_of(continuum, name, "continuum").value};
  };
  auto anisotropy = [&] {
    const Field& pxx = field_of(particles, "P_xx", "particle");
    const Field& pyy = field_of(particles, "P_yy", "particle");
    const auto& cxx = field_of(continuum, "P_xx", "continuum").value;
    const auto& cyy = field_of(continuum, "P_yy", "continuum").value;
    Values v{std::vector<double>(g.cells()), std::vector<double>(g.cells()), std::vector<double>(g.cells())};
    for (std::size_t k = 0; k < g.cells(); ++k) {
      const double p = 0.5 * (pxx.value[k] + pyy.value[k]);
      v.particles[k] = (pyy.value[k] - pxx.value[k]) / p;
      v.error[k] = pxx.error.empty() ? 0.0 : std::hypot(pxx.error[k], pyy.error[k]) / p;
      v.continuum[k] = (cyy[k] - cxx[k]) / (0.5 * (cxx[k] + cyy[k]));
    }
    return v;
  };
  const std::vector<std::pair<std::string, Values>> fields = {
      {"u_x", velocity("u_x")}, {"u_y", velocity("u_y")}, {"normal_stress_difference", anisotropy()}};
  std::vector<FlowFieldComparison> out;
  for (const auto& [name, v] : fields) {
    struct Sums {
      int bins = 0;
      double p = 0, e2 = 0, c = 0, p2 = 0, c2 = 0, d2 = 0;
    } sums[5];
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t k = g.index(i, j);
        if (!std::isfinite(v.particles[k])) continue;
        const auto in = regions_of(g, i, j);
        for (int r = 0; r < 5; ++r)
          if (in[r]) {
            auto& s = sums[r];
            ++s.bins, s.p += v.particles[k], s.e2 += v.error[k] * v.error[k], s.c += v.continuum[k];
            s.p2 += v.particles[k] * v.particles[k], s.c2 += v.continuum[k] * v.continuum[k];
            s.d2 += (v.particles[k] - v.continuum[k]) * (v.particles[k] - v.continuum[k]);
          }
      }
    FlowFieldComparison f{name, {}};
    for (int r = 0; r < 5; ++r) {
      const auto& s = sums[r];
      if (s.bins == 0) continue;
      const double b = s.bins;
      f.regions.push_back({kRegions[r], s.bins, s.p / b, std::sqrt(s.e2) / b, s.c / b, std::sqrt(s.p2 / b),
                           std::sqrt(s.c2 / b), std::sqrt(s.d2 / b), std::sqrt(s.e2 / b)});
    }
    out.push_back(std::move(f));
  }
  return out;
}

nlohmann::json to_json(const std::vector<FlowFieldComparison>& comparisons) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& f : comparisons) {
    nlohmann::json regions = nlohmann::json::object();
    for (const auto& r : f.regions)
      regions[r.region] = {{"bins", r.bins},
                           {"particles", r.particles},
                           {"particles_error", r.particles_error},
                           {"continuum", r.continuum},
                           {"particles_rms", r.particles_rms},
                           {"continuum_rms", r.continuum_rms},
                           {"difference_rms", r.difference_rms},
                           {"noise_rms", r.noise_rms}};
    j[f.field] = regions;
  }
  return j;
}

nlohmann::json flow_structure(const nlohmann::json& particle_summary, const nlohmann::json& flow_summary) {
  auto side = [&](const nlohmann::json& s) {
    nlohmann::json out{{"u_max", s.value("u_max", 0.0)},
                       {"n_cells", s.value("n_cells", 0)},
                       {"cells", s.value("cells", nlohmann::json::array())},
                       {"n_flow_centers", s.value("n_flow_centers", 0)},
                       {"flow_centers", s.value("flow_centers", nlohmann::json::array())}};
    if (s.contains("u_max_err")) out["u_max_err"] = s["u_max_err"];
    out["amplitudes"] = s.value("amplitudes", nlohmann::json::array());
    return out;
  };
  nlohmann::json j{{"particles", side(particle_summary)},
                   {"continuum", side(flow_summary.value("bins", nlohmann::json::object()))}};
  // The sense of rotation has one definition, the sign of the pattern amplitude the particles
  // resolve best (A > 0: the lower-left cell clockwise), read the same on both sides. (The
  // strongest detected cell of a quadrant is no definition: an eight-cell quadrant holds two
  // cells of opposite senses.)
  std::string pattern;
  double best = 2;  // resolved: |A| above two standard errors
  for (const auto& a : j["particles"]["amplitudes"]) {
    if (!a["value"].is_number() || !a["error"].is_number() || !(a["error"].get<double>() > 0)) continue;
    const double z = std::abs(a["value"].get<double>()) / a["error"].get<double>();
    if (z > best) best = z, pattern = a["name"].get<std::string>();
  }
  j["sense_pattern"] = pattern.empty() ? nlohmann::json(nullptr) : nlohmann::json(pattern);
  // A continuum state without flow has amplitudes of round-off (1e-17), not a sense; with
  // flow they are 1e-4 and more.
  constexpr double kRoundOffAmplitude = 1e-9;
  for (const char* name : {"particles", "continuum"}) {
    nlohmann::json sign = nullptr;  // +1 counter-clockwise, as the cells' signs
    for (const auto& a : j[name]["amplitudes"])
      if (!pattern.empty() && a["name"] == pattern && a["value"].is_number() &&
          std::abs(a["value"].get<double>()) > kRoundOffAmplitude)
        sign = a["value"].get<double>() > 0 ? -1 : 1;
    j[name]["lower_left_sign"] = sign;
  }
  j["same_sense"] = !j["particles"]["lower_left_sign"].is_null() &&
                    j["particles"]["lower_left_sign"] == j["continuum"]["lower_left_sign"];
  return j;
}

}  // namespace zerog::coupling
