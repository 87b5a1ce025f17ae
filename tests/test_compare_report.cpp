// The compare report's statements about the convective structure, on synthetic summaries.
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "zerog/coupling/compare.hpp"

namespace {
using zerog::coupling::flow_structure;
using zerog::coupling::markdown_report;

nlohmann::json amplitudes(double four, double eight, double error) {
  return nlohmann::json::array({{{"name", "four_cell"}, {"value", four}, {"error", error}},
                                {{"name", "eight_cell"}, {"value", eight}, {"error", error}}});
}

TEST(CompareReport, OneSenseFromTheAmplitudeInTableAndConclusion) {
  // The small box's eight cells: both amplitudes have the particles' signs (eight_cell well
  // resolved), but the strongest detected cell of the lower-left quadrant turns one way in
  // the particles and the other in the continuum (the quadrant holds two cells of opposite
  // senses). The report said "the other way"; one definition says "the same way".
  nlohmann::json particles{{"u_max", 0.01}, {"u_max_err", 0.001}, {"amplitudes", amplitudes(-0.002, 0.009, 0.0003)},
                           {"n_cells", 2}, {"n_flow_centers", 0}, {"flow_centers", nlohmann::json::array()},
                           {"cells", nlohmann::json::array({{{"x", 0.2}, {"y", 0.4}, {"sign", -1}, {"significance", 9}},
                                                            {{"x", 0.7}, {"y", 0.4}, {"sign", 1}, {"significance", 3}}})}};
  nlohmann::json bins = particles;
  bins.erase("u_max_err");
  bins["amplitudes"] = amplitudes(-0.001, 0.003, 0.0);
  bins["cells"][0]["significance"] = 1;  // now the counter-clockwise cell is the strongest
  const auto structure = flow_structure(particles, nlohmann::json{{"bins", bins}});
  EXPECT_EQ(structure["sense_pattern"], "eight_cell");
  EXPECT_EQ(structure["particles"]["lower_left_sign"], -1);  // A > 0: clockwise
  EXPECT_EQ(structure["continuum"]["lower_left_sign"], -1);
  EXPECT_TRUE(structure["same_sense"].get<bool>());
  const auto report = markdown_report({}, nlohmann::json::object(), nlohmann::json::object(), structure);
  EXPECT_NE(report.find("Both turn the same way"), std::string::npos) << report;
  EXPECT_NE(report.find("the sign of the eight_cell amplitude"), std::string::npos) << report;

  // A continuum amplitude of the other sign turns the other way, in the table and the text.
  bins["amplitudes"] = amplitudes(-0.001, -0.003, 0.0);
  const auto other = flow_structure(particles, nlohmann::json{{"bins", bins}});
  EXPECT_FALSE(other["same_sense"].get<bool>());
  EXPECT_NE(markdown_report({}, nlohmann::json::object(), nlohmann::json::object(), other).find("turns the other way"),
            std::string::npos);

  // Nothing resolved by the particles: no sense claimed.
  particles["amplitudes"] = amplitudes(0.0001, 0.0002, 0.0003);
  const auto none = flow_structure(particles, nlohmann::json{{"bins", bins}});
  EXPECT_TRUE(none["sense_pattern"].is_null());
  EXPECT_FALSE(none["same_sense"].get<bool>());
  const auto silent = markdown_report({}, nlohmann::json::object(), nlohmann::json::object(), none);
  EXPECT_EQ(silent.find("Both turn the same way"), std::string::npos) << silent;
  EXPECT_EQ(silent.find("turns the other way"), std::string::npos) << silent;
}

TEST(CompareReport, AContinuumStateWithoutFlowHasNoSense) {
  // At alpha_w = 1 the continuum's amplitudes are round-off: no sense of rotation, whatever
  // their sign, while the particles' resolved amplitude still gives theirs.
  nlohmann::json particles{{"u_max", 0.01}, {"u_max_err", 0.002}, {"amplitudes", amplitudes(0.0001, 0.0012, 0.0003)},
                           {"n_cells", 0}, {"n_flow_centers", 0}, {"flow_centers", nlohmann::json::array()},
                           {"cells", nlohmann::json::array()}};
  nlohmann::json bins = particles;
  bins.erase("u_max_err");
  bins["u_max"] = 0.0;
  bins["amplitudes"] = amplitudes(-3e-18, 2e-17, 0.0);
  const auto s = flow_structure(particles, {{"bins", bins}});
  EXPECT_EQ(s["particles"]["lower_left_sign"], -1) << s;
  EXPECT_TRUE(s["continuum"]["lower_left_sign"].is_null()) << s;
  EXPECT_FALSE(s["same_sense"].get<bool>());
}

}  // namespace
