// The case loader: derived quantities against the closed forms of physics.md section 1,
// defaults, and the overrides. (Each rejection is tested through the program in test_cli.)
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "zerog/core/case.hpp"
#include "zerog/core/errors.hpp"

namespace {
using zerog::parse_case;

TEST(Case, LargeReferenceBox) {
  const auto c = parse_case("[physics]\nL_over_lambda = 15\nalpha = 0.9\nalpha_w = 0.6\n", "t");
  // n L^2 = 225 / (16 phi) = 14062.5 exactly; ties round to even as in the reference work.
  EXPECT_EQ(c.derived.N, 14062);
  EXPECT_NEAR(c.derived.L_sigma, 3323.35, 0.01);
  EXPECT_NEAR(c.derived.lambda_sigma, 221.5567 * 14062.5 / 14062.0, 1e-3);  // lambda ~ 1/N at fixed L
  EXPECT_NEAR(c.derived.packing_fraction, 1e-3 * 14062 / 14062.5, 1e-15);
  EXPECT_NEAR(c.derived.knudsen, c.derived.lambda_sigma / c.derived.L_sigma, 1e-15);
  EXPECT_EQ(c.walls.x, zerog::WallKind::inelastic);
  EXPECT_EQ(c.walls.y, zerog::WallKind::thermal);
  EXPECT_EQ(c.physics.T_bottom, 1.0);
}

TEST(Case, SmallReferenceBox) {
  const auto c = parse_case("[physics]\nL_over_lambda = 1.875\nalpha = 1\n", "t");
  EXPECT_EQ(c.derived.N, 220);
  EXPECT_NEAR(c.derived.L_sigma, 415.42, 0.01);
}

TEST(Case, NumberAndSideInSigma) {
  const auto c = parse_case("[physics]\nL_sigma = 100\nN = 1000\nalpha = 1\n", "t");
  EXPECT_EQ(c.derived.N, 1000);
  EXPECT_DOUBLE_EQ(c.derived.packing_fraction, 1000 * std::numbers::pi / 4 / 1e4);
  EXPECT_DOUBLE_EQ(c.derived.lambda_sigma, 1 / (2 * std::sqrt(std::numbers::pi) * 0.1));
}

TEST(Case, NumberAndSideInLambda) {
  const auto c = parse_case("[physics]\nL_over_lambda = 2\nN = 500\nalpha = 1\n", "t");
  EXPECT_NEAR(c.derived.L_over_lambda, 2.0, 1e-12);
  EXPECT_EQ(c.derived.N, 500);
}

TEST(Case, OverridesReplaceAndCreateKeys) {
  const auto c = parse_case("[physics]\nL_over_lambda = 15\nalpha = 0.9\n", "t",
                            {{"physics.alpha", "0.7"}, {"walls.x", "periodic"},
                             {"particles.grid", "[8, 4]"}, {"physics.T_top", "2"}});
  EXPECT_EQ(c.physics.alpha, 0.7);
  EXPECT_EQ(c.walls.x, zerog::WallKind::periodic);
  EXPECT_EQ(c.particles.grid, (std::array<int, 2>{8, 4}));
  EXPECT_EQ(c.physics.T_top, 2.0);
  EXPECT_EQ(c.physics.T_bottom, 1.0);
  EXPECT_EQ(c.parameters["physics"]["alpha"], 0.7);
}

TEST(Case, OverrideHoldingALineBreakIsRefusedNotCut) {
  // The value is one TOML line: what follows a line break was dropped without a word.
  try {
    zerog::parse_override("physics.alpha=0.5\nphysics.alpha_w=0.1");
    ADD_FAILURE() << "no InputError";
  } catch (const zerog::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--set physics.alpha=0.5\\x0aphysics.alpha_w=0.1: holds a control character "
                                         "(a line break); accepted: one KEY=VALUE per --set"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(zerog::parse_override(std::string("physics.alpha=0.5\0", 18)), zerog::InputError);
  EXPECT_EQ(zerog::parse_override("particles.grid=[8,\t4]").value, "[8,\t4]");
}

TEST(Case, OverrideTyposAndModelNamesAreNamedAsSuch) {
  // A --set key the schema lacks is the --set's, not the case file's; a model key off by case
  // or a letter or two gets its suggestion.
  const std::string text = "[physics]\nL_over_lambda = 15\nalpha = 0.9\n";
  const auto message = [&](const std::vector<zerog::Override>& set) {
    try {
      parse_case(text, "case.toml", set);
    } catch (const zerog::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no InputError");
  };
  auto why = message({{"physics.alpah", "0.9"}});
  EXPECT_EQ(why.rfind("--set physics.alpah=0.9: unknown key 'physics.alpah' (did you mean 'physics.alpha'?)", 0), 0u)
      << why;
  for (const std::string wrong : {"R13", "Navier-Stokes", "grad31"}) {
    why = message({{"continuum.model", wrong}});
    EXPECT_NE(why.find("did you mean \""), std::string::npos) << why;
  }
  why = message({{"continuum.model", "R13"}});
  EXPECT_NE(why.find("continuum.model = \"R13\": did you mean \"r13\"? accepted \"navier-stokes\""), std::string::npos)
      << why;
}

TEST(Case, OverridingOneOfTwoAlternativeKeysReplacesTheOther) {
  // A case in collisions per disk and in L/lambda, overridden in tau and in sigma: no
  // "not both" error, the override wins.
  const auto c = parse_case("[physics]\nL_over_lambda = 15\nalpha = 0.9\n[particles]\nwarmup = 200\nsample = 2000\n", "t",
                            {{"particles.sample_time", "1e6"}, {"particles.warmup_time", "5e4"}, {"physics.L_sigma", "500"}});
  EXPECT_EQ(c.particles.sample.unit, zerog::RunLength::Unit::time);
  EXPECT_EQ(c.particles.sample.value, 1e6);
  EXPECT_EQ(c.particles.warmup.value, 5e4);
  EXPECT_EQ(c.derived.L_sigma, 500.0);
}

TEST(Case, RunLengthsInCollisionsOrTime) {
  const auto c = parse_case("[physics]\nL_sigma = 50\nN = 10\nalpha = 1\n[particles]\nwarmup_time = 5\nsample = 30\n", "t");
  EXPECT_EQ(c.particles.warmup.unit, zerog::RunLength::Unit::time);
  EXPECT_EQ(c.particles.warmup.value, 5.0);
  EXPECT_EQ(c.particles.sample.unit, zerog::RunLength::Unit::collisions_per_particle);
}

TEST(Case, ErrorsNameKeyValueAndAcceptedRange) {
  try {
    parse_case("[physics]\nL_over_lambda = 15\nalpha = 1.5\n", "case.toml");
    FAIL() << "no error";
  } catch (const zerog::InputError& e) {
    EXPECT_STREQ(e.what(), "case.toml: physics.alpha = 1.5: out of range: accepted 0 < alpha <= 1");
  }
}

}  // namespace
