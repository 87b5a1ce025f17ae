#include <algorithm>
#include <iostream>

#include <fmt/format.h>

#include "commands.hpp"
#include "zerog/core/coefficients.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/core/output.hpp"
#include "zerog/core/version.hpp"

namespace zerog::app {
namespace {

nlohmann::json to_json(const TransportCoefficients& c) {
  nlohmann::json j = {{"alpha", c.alpha},   {"a2", c.a2},       {"zeta", c.zeta},
                      {"nu_eta", c.nu_eta}, {"eta", c.eta},     {"nu_kappa", c.nu_kappa},
                      {"kappa", c.kappa},   {"mu", c.mu},       {"kappa_minus_mu", c.kappa_minus_mu}};
  const auto why = c.singularity();
  j["singular"] = why.empty() ? nlohmann::json(nullptr) : nlohmann::json(why);
  return j;
}

std::vector<double> parse_range(const std::string& text) {
  double start = 0, stop = 0;
  int count = 0;
  char c1 = 0, c2 = 0;
  std::istringstream in(text);
  if (!(in >> start >> c1 >> stop >> c2 >> count) || c1 != ':' || c2 != ':' || count < 1 || !in.eof())
    throw InputError(fmt::format("--range {}: expected START:STOP:COUNT, e.g. 0.05:1:96", text));
  std::vector<double> values;
  for (int i = 0; i < count; ++i)
    values.push_back(count == 1 ? start : start + (stop - start) * i / (count - 1));
  return values;
}

}  // namespace

Action add_coefficients(CLI::App& app) {
  auto* command = app.add_subcommand(
      "coefficients",
      "Reduced Navier-Stokes coefficients of inelastic hard disks (d = 2, standard first Sonine):\n"
      "a2, zeta* (units nu0), eta* (eta0), kappa* (kappa0), mu* (T kappa0 / n), kappa*-mu*");
  struct Options {
    std::vector<double> alphas;
    std::string range, sonine = "standard", out;
    bool json = false, overwrite = false;
  };
  auto o = std::make_shared<Options>();
  command->add_option("--alpha", o->alphas, "Normal restitution 0 < alpha <= 1 (repeatable)");
  command->add_option("--range", o->range, "START:STOP:COUNT, evenly spaced alphas");
  command->add_option("--sonine", o->sonine, "Sonine approximation: standard")->default_val("standard");
  command->add_flag("--json", o->json, "Print JSON: an object for one alpha, an array for several");
  command->add_option("--out", o->out, "Also write coefficients.json and summary.json to this folder");
  command->add_flag("--overwrite", o->overwrite, "Reuse an --out folder that holds a finished run");
  return [=] {
    if (o->sonine != "standard")
      throw InputError(fmt::format("--sonine {}: accepted \"standard\"", o->sonine));
    std::vector<double> alphas = o->alphas;
    if (!o->range.empty()) {
      auto more = parse_range(o->range);
      alphas.insert(alphas.end(), more.begin(), more.end());
    }
    if (alphas.empty()) throw InputError("give --alpha A (repeatable) or --range START:STOP:COUNT");
    nlohmann::json all = nlohmann::json::array();
    std::vector<TransportCoefficients> rows;
    std::vector<double> singular;
    for (double alpha : alphas) {
      rows.push_back(transport_coefficients(alpha));
      all.push_back(to_json(rows.back()));
      if (auto why = rows.back().singularity(); !why.empty()) {
        singular.push_back(alpha);
        if (alphas.size() == 1) fmt::print(stderr, "zerog coefficients: warning: alpha = {}: {}\n", alpha, why);
      }
    }
    if (alphas.size() > 1 && !singular.empty())
      fmt::print(stderr, "zerog coefficients: warning: {} of {} alphas (from {} to {}) are singular "
                 "(kappa* - mu* <= 0 or a negative denominator): see \"singular\" in the JSON\n",
                 singular.size(), alphas.size(), *std::min_element(singular.begin(), singular.end()),
                 *std::max_element(singular.begin(), singular.end()));
    if (o->json) {
      std::cout << (all.size() == 1 ? all[0] : all).dump(2) << "\n";
    } else {
      fmt::print("{:>8} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}\n", "alpha", "a2", "zeta*",
                 "eta*", "kappa*", "mu*", "kappa*-mu*");
      for (const auto& c : rows)
        fmt::print("{:8.4f} {:12.6g} {:12.6g} {:12.6g} {:12.6g} {:12.6g} {:12.6g}\n", c.alpha, c.a2,
                   c.zeta, c.eta, c.kappa, c.mu, c.kappa_minus_mu);
    }
    if (!o->out.empty()) {
      prepare_output_on_rank0({o->out, o->overwrite});
      write_json_atomically(std::filesystem::path(o->out) / "coefficients.json", all);
      write_json_atomically(std::filesystem::path(o->out) / "summary.json",
                            {{"command", "coefficients"}, {"zerog_version", version()},
                             {"sonine", o->sonine}, {"count", all.size()}});
    }
    return 0;
  };
}

}  // namespace zerog::app
