#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "commands.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/core/field_file.hpp"
#include "zerog/core/output.hpp"
#include "zerog/core/version.hpp"
#include "zerog/coupling/compare.hpp"

namespace zerog::app {

Action add_compare(CLI::App& app) {
  auto* command = app.add_subcommand(
      "compare",
      "Particle fields (RUN_DIR/fields.h5) against a continuum base state on the same bins\n"
      "(BASE_DIR/basestate_bins.h5): relative differences of T and n in the bulk and along each wall.\n"
      "Writes DIR/comparison.json, summary.json, report.md and plots/basestate_vs_particles.png");
  struct Options {
    std::string run, base, out = "out/compare";
    bool overwrite = false;
  };
  auto o = std::make_shared<Options>();
  command->add_option("run", o->run, "Particle run folder (zerog simulate)")->required();
  command->add_option("base", o->base, "Base-state folder (zerog basestate)")->required();
  command->add_option("--out", o->out, "Output folder")->default_val("out/compare");
  command->add_flag("--overwrite", o->overwrite, "Reuse an --out folder that holds a finished comparison");
  return [=] {
    namespace fs = std::filesystem;
    const fs::path fields = fs::path(o->run) / "fields.h5", bins = fs::path(o->base) / "basestate_bins.h5";
    if (!fs::exists(fields)) throw InputError(fmt::format("{}: no fields.h5 (a particle run folder is expected)", o->run));
    if (!fs::exists(bins)) throw InputError(fmt::format("{}: no basestate_bins.h5 (a base-state folder is expected)", o->base));
    const FieldSet particles = read_field_file(fields), continuum = read_field_file(bins);
    const auto comparisons = coupling::compare_fields(particles, continuum);
    const auto& physics = particles.parameters["physics"];
    const double L = particles.grid.Lx_sigma, lambda = particles.grid.lambda_sigma;
    const nlohmann::json context = {{"particles", o->run}, {"continuum", o->base}, {"L_over_lambda", L / lambda},
                                    {"knudsen", lambda / L}, {"alpha", physics.value("alpha", 0.0)},
                                    {"alpha_w", physics.value("alpha_w", 0.0)}};
    for (const char* key : {"alpha", "alpha_w", "L_over_lambda"})
      if (std::abs(particles.parameters["physics"].value(key, 0.0) - continuum.parameters["physics"].value(key, 0.0)) >
          1e-9 * (1 + std::abs(particles.parameters["physics"].value(key, 0.0))))
        fmt::print(stderr, "zerog compare: warning: physics.{} differs between the particle run and the base state\n", key);
    prepare_output_folder(o->out, o->overwrite);
    const fs::path out = o->out;
    write_json_atomically(out / "comparison.json", {{"particles", fs::absolute(o->run).string()},
                                                    {"continuum", fs::absolute(o->base).string()}});
    write_text_atomically(out / "report.md", coupling::markdown_report(comparisons, context));
    write_json_atomically(out / "summary.json", {{"command", "compare"}, {"zerog_version", version()},
                                                 {"context", context}, {"comparison", coupling::to_json(comparisons)}});
    if (run_plot_script({o->out}) != 0) throw RuntimeFailure("the comparison figure could not be drawn");
    fmt::print("report: {}\n", (out / "report.md").string());
    return 0;
  };
}

}  // namespace zerog::app
