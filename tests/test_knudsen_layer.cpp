// The Knudsen layer that zerog compare adds to continuum flows: its measured function, its
// bin means, and what it does to fields on synthetic bins.
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "zerog/coupling/knudsen_layer.hpp"

namespace {
using zerog::FieldGrid;
using zerog::FieldSet;
using zerog::coupling::add_knudsen_layer;
using zerog::coupling::kElasticDiskKnudsenLayer;
using zerog::coupling::knudsen_layer_mean;

/// (distance, defect) rows of the committed data file the table was written from.
std::vector<std::pair<double, double>> committed_layer() {
  std::ifstream in(std::string(CASES_DIR) + "/../docs/data/knudsen_layer_elastic.csv");
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::pair<double, double>> rows;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string d, v;
    std::getline(s, d, ','), std::getline(s, v, ',');
    rows.emplace_back(std::stod(d), std::stod(v));
  }
  return rows;
}

/// The exact mean of the piecewise-linear layer (first value to the wall, zero from 3) over
/// [a, b]: the trapezoid of every linear piece, independently of the code's quadrature.
double exact_mean(double a, double b) {
  std::vector<std::pair<double, double>> knots{{0.0, kElasticDiskKnudsenLayer.front().defect}};
  for (const auto& p : kElasticDiskKnudsenLayer) knots.emplace_back(p.distance, p.defect);
  knots.emplace_back(3.0, 0.0);
  knots.emplace_back(1e9, 0.0);
  double integral = 0;
  for (std::size_t k = 1; k < knots.size(); ++k) {
    const auto [x0, y0] = knots[k - 1];
    const auto [x1, y1] = knots[k];
    const double lo = std::max(a, x0), hi = std::min(b, x1);
    if (hi <= lo) continue;
    auto at = [&](double x) { return y0 + (y1 - y0) * (x - x0) / (x1 - x0); };
    integral += 0.5 * (at(lo) + at(hi)) * (hi - lo);
  }
  return integral / (b - a);
}

/// Bins of a box with thermal walls at y = 0 and L, uniform n and T, a uniform heat flux q_y.
FieldSet flow_bins(const std::string& walls, const std::string& model, double q_y) {
  const int nx = 4, ny = 40;
  const double n = 0.01, L = 400;  // lambda = 1 / (2 sqrt(pi) n) = 28.2 sigma: 2.8 bins
  FieldSet f{FieldGrid{nx, ny, L, L, 28.2}, {}, {}, {}};
  const std::size_t cells = f.grid.cells();
  for (const char* name : {"n", "T", "q_x", "q_y", "u_x", "u_y"}) f.fields.push_back({name, "", std::vector<double>(cells, 0.0), {}});
  for (std::size_t k = 0; k < cells; ++k) f.fields[0].value[k] = n, f.fields[1].value[k] = 1.0, f.fields[3].value[k] = q_y;
  f.parameters = {{"walls", {{"x", "periodic"}, {"y", "thermal"}}}, {"continuum", {{"walls", walls}, {"model", model}}}};
  return f;
}

TEST(KnudsenLayer, TheTableIsTheCommittedMeasurement) {
  const auto rows = committed_layer();
  ASSERT_EQ(rows.size(), kElasticDiskKnudsenLayer.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_DOUBLE_EQ(kElasticDiskKnudsenLayer[k].distance, rows[k].first) << k;
    EXPECT_DOUBLE_EQ(kElasticDiskKnudsenLayer[k].defect, rows[k].second) << k;
  }
}

TEST(KnudsenLayer, BinMeansAreThoseOfThePiecewiseLinearFunction) {
  for (auto [a, b] : {std::pair{0.0, 0.1}, {0.0, 0.5}, {0.3, 1.7}, {2.5, 3.5}, {3.0, 5.0}, {0.0, 10.0}})
    EXPECT_NEAR(knudsen_layer_mean(a, b), exact_mean(a, b), 1e-5) << a << " " << b;
  EXPECT_DOUBLE_EQ(knudsen_layer_mean(3.0, 4.0), 0.0);
}

TEST(KnudsenLayer, HeatIntoTheGasWarmsTheBinsAtTheWallAtTheirPressure) {
  const double q = 2e-4;  // into the gas at the bottom wall, out of it at the top
  FieldSet f = flow_bins("kinetic", "navier-stokes", q);
  const auto done = add_knudsen_layer(f);
  ASSERT_TRUE(done.value("applied", false)) << done;
  const auto& n = f.fields[0].value;
  const auto& T = f.fields[1].value;
  const double lambda_w = 1 / (2 * std::sqrt(std::numbers::pi) * 0.01), h = 10.0;
  const double gradient = -q / (2 * std::sqrt(1 / std::numbers::pi));  // -q_n / kappa0(T = 1)
  for (int j = 0; j < 40; ++j) {
    const double d0 = std::min(j, 39 - j) * h / lambda_w;
    const double expected = d0 >= 3 ? 0.0 : lambda_w * gradient * exact_mean(d0, d0 + h / lambda_w) * (j < 20 ? 1 : -1);
    for (int i = 0; i < 4; ++i) {
      const std::size_t k = f.grid.index(i, j);
      EXPECT_NEAR(T[k] - 1.0, expected, 1e-7) << j;
      EXPECT_NEAR(n[k] * T[k], 0.01, 1e-15) << j;
    }
  }
  // The gas next to the heating wall is nearer its temperature than the profile extrapolated.
  EXPECT_GT(T[f.grid.index(0, 0)], 1.0);
  EXPECT_LT(T[f.grid.index(0, 39)], 1.0);
  EXPECT_EQ(done.value("bins", 0), 4 * 2 * 9);  // 3 lambda_w = 8.5 bins: 9 rows a wall
}

TEST(KnudsenLayer, NotAddedBeyondTheLinearLayer) {
  // q = 4e-3: lambda_w |dT/dn| / T = 28.2 * 4e-3 / (2 / sqrt(pi)) = 0.1, twice the limit.
  FieldSet f = flow_bins("kinetic", "grad13", 4e-3);
  const auto done = add_knudsen_layer(f);
  EXPECT_FALSE(done.value("applied", true)) << done;
  EXPECT_NEAR(done.value("largest_reduced_gradient", 0.0), 0.1, 1e-3) << done;
  EXPECT_NE(done.value("why", "").find("beyond the 0.05 up to which"), std::string::npos) << done;
  for (double T : f.fields[1].value) EXPECT_EQ(T, 1.0);
}

TEST(KnudsenLayer, NotAddedWhereTheLayersOfOppositeWallsOverlap) {
  FieldSet f = flow_bins("kinetic", "navier-stokes", 2e-4);
  for (double& n : f.fields[0].value) n = 0.002;  // lambda_w = 141 sigma: the box is 2.8 lambda_w wide
  const auto done = add_knudsen_layer(f);
  EXPECT_FALSE(done.value("applied", true)) << done;
  EXPECT_NE(done.value("why", "").find("overlap"), std::string::npos) << done;
  for (double T : f.fields[1].value) EXPECT_EQ(T, 1.0);
}

TEST(KnudsenLayer, NotAddedWithFixedWallsOrToAModelWithItsOwn) {
  for (auto [walls, model] : {std::pair{"fixed", "navier-stokes"}, {"kinetic", "r13"}}) {
    FieldSet f = flow_bins(walls, model, 2e-4);
    const auto done = add_knudsen_layer(f);
    EXPECT_FALSE(done.value("applied", true)) << walls << " " << model;
    EXPECT_FALSE(done.value("why", "").empty());
    for (double T : f.fields[1].value) EXPECT_EQ(T, 1.0);
  }
}

}  // namespace
