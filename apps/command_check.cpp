#include <iostream>

#include <fmt/format.h>

#include "commands.hpp"

namespace zerog::app {

Action add_check(CLI::App& app) {
  auto* command = app.add_subcommand("check", "Validate a case file and print the derived quantities");
  auto options = std::make_shared<CaseOptions>();
  auto json = std::make_shared<bool>(false);
  add_case_options(*command, *options);
  command->add_flag("--json", *json, "Print JSON (keys N, L_sigma, lambda_sigma, packing_fraction, knudsen, ...)");
  return [=] {
    const Case c = options->load();
    const auto& d = c.derived;
    if (*json) {
      std::cout << derived_json(c).dump(2) << "\n";
    } else {
      fmt::print("{}: valid\n", c.source);
      fmt::print("  N                {}\n", d.N);
      fmt::print("  L                {:.6f} sigma = {:.6f} lambda\n", d.L_sigma, d.L_over_lambda);
      fmt::print("  lambda           {:.6f} sigma (mean free path)\n", d.lambda_sigma);
      fmt::print("  packing fraction {:.6e} (n = {:.6e} sigma^-2)\n", d.packing_fraction, d.number_density);
      fmt::print("  Knudsen number   {:.6f} (lambda / L)\n", d.knudsen);
      fmt::print("  walls            x: {}, y: {}\n", to_string(c.walls.x), to_string(c.walls.y));
      fmt::print("  alpha, alpha_w   {}, {}\n", c.physics.alpha, c.physics.alpha_w);
    }
    return 0;
  };
}

}  // namespace zerog::app
