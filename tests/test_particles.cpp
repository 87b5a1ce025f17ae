// Particle engine: exact invariants and bookkeeping (fixed seeds).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "zerog/core/case.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/particles/engine.hpp"
#include "zerog/particles/event_queue.hpp"

namespace {
using namespace zerog;
using namespace zerog::particles;

Engine make_engine(const std::string& toml, std::vector<Override> set = {}) {
  return Engine(EngineSettings::from_case(parse_case(toml, "test", set)));
}

const std::string kPeriodicElastic =
    "[physics]\nL_sigma = 100\nN = 1273\nalpha = 1\n[walls]\nx = \"periodic\"\ny = \"periodic\"\n";  // phi = 0.1

TEST(EventQueue, DrainsLikeASortedReference) {
  Random random(7);
  const std::int32_t n = 500;
  EventQueue queue(n);
  std::vector<double> key(n);
  for (std::int32_t i = 0; i < n; ++i) {
    key[i] = i % 50 == 0 ? kNever : random.uniform() * 100.0;
    if (i % 7 == 0) key[i] = 42.0;  // ties pop by id
    queue.update(i, key[i]);
  }
  queue.rebuild(0.0);
  double last = -1;
  for (int step = 0; step < 20000; ++step) {
    std::vector<std::int32_t> order(n);
    for (std::int32_t i = 0; i < n; ++i) order[i] = i;
    const auto expected = *std::min_element(order.begin(), order.end(), [&](auto a, auto b) {
      return key[a] < key[b] || (key[a] == key[b] && a < b);
    });
    ASSERT_EQ(queue.top(), expected) << "step " << step;
    ASSERT_EQ(queue.top_time(), key[expected]);
    if (!std::isfinite(key[expected])) break;
    ASSERT_GE(key[expected], last);
    last = key[expected];
    // Like the engine: the popped entry moves later; now and then another moves anywhere ahead.
    key[expected] += random.uniform() < 0.01 ? 1e4 : random.uniform() * 2.0;
    queue.update(expected, key[expected]);
    if (step % 3 == 0) {
      const auto other = static_cast<std::int32_t>(random.uniform() * n);
      key[other] = random.uniform() < 0.05 ? kNever : last + random.uniform() * 5.0;
      queue.update(other, key[other]);
    }
    if (step == 10000) {  // the time-origin reset keeps the order
      for (auto& k : key) k -= last;
      queue.shift(last);
      last = 0;
    }
  }
}

// Both ways of storing the cells: every invariant below holds in each.
class EachStorage : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(Storages, EachStorage, ::testing::Values("arrays", "lists"));

TEST_P(EachStorage, ElasticPeriodicConservesEnergyAndMomentumWithoutOverlap) {
  auto engine = make_engine(kPeriodicElastic, {{"particles.storage", GetParam()}});
  ASSERT_EQ(engine.storage(), GetParam() == "lists" ? CellStorage::lists : CellStorage::arrays);
  const double e0 = engine.kinetic_energy();
  const Vec p0 = engine.momentum();
  EXPECT_LT(std::abs(p0[0]) + std::abs(p0[1]), 1e-10);
  double worst_overlap = 0;
  while (engine.tally().pair_collisions < 1000000) {
    engine.step();
    if (engine.tally().events % 100000 == 0) worst_overlap = std::max(worst_overlap, engine.max_overlap());
  }
  engine.synchronise();
  EXPECT_NEAR(engine.kinetic_energy() / e0, 1.0, 1e-11);
  const Vec p = engine.momentum();
  EXPECT_LT(std::abs(p[0]) + std::abs(p[1]), 1e-9);
  EXPECT_LT(std::max(worst_overlap, engine.max_overlap()), 1e-10);
  EXPECT_EQ(engine.tally().energy_loss_collisions, 0.0);
}

TEST_P(EachStorage, CellSkinsMissNoCollisionAtAnyCellSide) {
  // A disk stays registered in its cell until it is 0.4 (side - sigma) past the edge; the
  // scan of the 3^d cells around it must still find every partner, whatever the side.
  // Elastic disks, periodic and walled: energy exact, no overlap, every centre in the box.
  for (const std::string walls : {"periodic", "elastic"}) {
    for (const char* side : {"1.2", "3", "8", "30"}) {
      auto engine = make_engine("[physics]\nL_sigma = 100\nN = 1273\nalpha = 1\n[walls]\nx = \"" + walls +
                                    "\"\ny = \"" + walls + "\"\n",
                                {{"particles.cell_size", side}, {"particles.storage", GetParam()}});
      const double e0 = engine.kinetic_energy(), margin = walls == "periodic" ? 0.0 : 0.5;
      double worst_overlap = 0, outside = 0;
      while (engine.tally().pair_collisions < 100000) {
        engine.step();
        if (engine.tally().events % 20000 == 0) {
          worst_overlap = std::max(worst_overlap, engine.max_overlap());
          for (std::int64_t i = 0; i < engine.size(); ++i)
            for (int a = 0; a < kDim; ++a)
              outside = std::max({outside, margin - engine.position(i)[a], engine.position(i)[a] - (100 - margin)});
        }
      }
      engine.synchronise();
      EXPECT_NEAR(engine.kinetic_energy() / e0, 1.0, 1e-11) << walls << " side " << side;
      EXPECT_LT(std::max(worst_overlap, engine.max_overlap()), 1e-10) << walls << " side " << side;
      EXPECT_LT(outside, 1e-9) << walls << " side " << side;
    }
  }
}

TEST_P(EachStorage, EnergyBudgetClosesWithThermalAndInelasticWalls) {
  for (const std::string gravity : {"0", "0.002"}) {
    auto engine = make_engine("[physics]\nL_over_lambda = 1.875\nalpha = 0.8\nalpha_w = 0.5\ngravity = " +
                                  gravity + "\n",
                              {{"particles.storage", GetParam()}});
    const double start = engine.kinetic_energy() + engine.potential_energy();
    while (engine.tally().pair_collisions < 50000) engine.step();
    engine.synchronise();
    const auto& t = engine.tally();
    double in = 0;
    for (double w : t.wall_energy_in) in += w;
    const double change = engine.kinetic_energy() + engine.potential_energy() - start;
    const double residual = change - (in - t.energy_loss_collisions - t.energy_loss_sidewalls);
    EXPECT_LT(std::abs(residual), 1e-12 * (std::abs(in) + t.energy_loss_collisions)) << "gravity " << gravity;
    EXPECT_GT(t.energy_loss_sidewalls, 0.0);
    EXPECT_GT(t.wall_collisions[2] + t.wall_collisions[3], 0u);
    EXPECT_LT(engine.max_overlap(), 1e-10);
  }
}

TEST_P(EachStorage, CheckpointResumesBitForBit) {
  const std::string toml = "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\nalpha_w = 0.7\n";
  auto original = make_engine(toml, {{"particles.storage", GetParam()}});
  // Past a time-origin reset, so the saved state has a non-zero origin.
  while (original.tally().events < Engine::kResetEvents + 12345) original.step();
  std::stringstream saved;
  original.save(saved);
  auto resumed = make_engine(toml, {{"particles.seed", "99"}, {"particles.storage", GetParam()}});  // state from the file
  resumed.load(saved);
  for (int k = 0; k < 300000; ++k) original.step(), resumed.step();
  ASSERT_EQ(original.time(), resumed.time());
  for (std::int64_t i = 0; i < original.size(); ++i) {
    for (int a = 0; a < kDim; ++a) {
      ASSERT_EQ(original.position(i)[a], resumed.position(i)[a]);
      ASSERT_EQ(original.velocity(i)[a], resumed.velocity(i)[a]);
    }
  }
  EXPECT_EQ(original.tally().pair_collisions, resumed.tally().pair_collisions);
  EXPECT_EQ(original.tally().energy_loss_sidewalls, resumed.tally().energy_loss_sidewalls);
}

TEST(Engine, CellGridFollowsTheDensityExactlyAndResumesBitForBit) {
  // Elastic disks settling under gravity: the grid chosen for the uniform start is re-chosen
  // for the dense bottom layer. Energy (kinetic + potential) is exact through the re-binning,
  // no disk ever overlaps, and a checkpoint taken after a change resumes bit for bit.
  const std::string toml =
      "[physics]\nL_sigma = 200\nN = 3000\nalpha = 1\ngravity = 0.1\n[walls]\nx = \"periodic\"\n"
      "y = \"elastic\"\n";
  auto engine = make_engine(toml);
  const int start_grid = engine.cells_per_side();
  const double start_energy = engine.kinetic_energy() + engine.potential_energy();
  double worst_overlap = 0;
  while (engine.cells_per_side() == start_grid && engine.tally().events < 20000000) {
    engine.step();
    if (engine.tally().events % 200000 == 0) worst_overlap = std::max(worst_overlap, engine.max_overlap());
  }
  ASSERT_NE(engine.cells_per_side(), start_grid) << "the grid never changed";
  for (int k = 0; k < 500000; ++k) engine.step();
  std::stringstream saved;
  engine.save(saved);
  auto resumed = make_engine(toml, {{"particles.seed", "5"}});
  resumed.load(saved);
  EXPECT_EQ(resumed.cells_per_side(), engine.cells_per_side());
  for (int k = 0; k < 3000000; ++k) engine.step(), resumed.step();
  for (std::int64_t i = 0; i < engine.size(); ++i)
    for (int a = 0; a < kDim; ++a) ASSERT_EQ(engine.position(i)[a], resumed.position(i)[a]);
  engine.synchronise();
  const double energy = engine.kinetic_energy() + engine.potential_energy();
  EXPECT_NEAR(energy / start_energy, 1.0, 1e-11);
  EXPECT_LT(std::max(worst_overlap, engine.max_overlap()), 1e-10);
}

TEST(Engine, StorageFollowsTheGasAsItClustersAndResumesBitForBit) {
  // A gas at packing fraction 0.07 starts uniform in lists of cells of about one disk; as
  // it cools and clusters (alpha = 0.5, TC model) the cost model moves it into arrays, then
  // into lists of one-sigma cells. The energy budget closes to round-off through both
  // changes, no disk overlaps, and a checkpoint taken in arrays resumes bit for bit through
  // the change back.
  const std::string toml =
      "[physics]\nL_sigma = 150\nN = 2000\nalpha = 0.5\n[walls]\nx = \"periodic\"\ny = \"periodic\"\n"
      "[particles]\ntc_time = 1e-4\n";
  auto engine = make_engine(toml);
  ASSERT_EQ(engine.storage(), CellStorage::lists);
  const double start_energy = engine.kinetic_energy();
  double worst_overlap = 0;
  const auto run_until = [&](Engine& e, CellStorage storage, Engine* twin) {
    const std::uint64_t limit = e.tally().events + 5000000;
    while (e.storage() != storage && e.tally().events < limit) {
      e.step();
      if (twin) twin->step();
      if (e.tally().events % 50000 == 0) worst_overlap = std::max(worst_overlap, e.max_overlap());
    }
  };
  run_until(engine, CellStorage::arrays, nullptr);
  ASSERT_EQ(engine.storage(), CellStorage::arrays) << "the gas never moved into arrays";
  for (int k = 0; k < 100000; ++k) engine.step();
  std::stringstream saved;
  engine.save(saved);
  auto resumed = make_engine(toml, {{"particles.seed", "5"}});
  resumed.load(saved);
  EXPECT_EQ(resumed.storage(), CellStorage::arrays);
  EXPECT_EQ(resumed.cells_per_side(), engine.cells_per_side());
  run_until(engine, CellStorage::lists, &resumed);
  ASSERT_EQ(engine.storage(), CellStorage::lists) << "the gas never moved back into lists";
  for (int k = 0; k < 100000; ++k) engine.step(), resumed.step();
  EXPECT_EQ(resumed.storage(), CellStorage::lists);
  for (std::int64_t i = 0; i < engine.size(); ++i)
    for (int a = 0; a < kDim; ++a) {
      ASSERT_EQ(engine.position(i)[a], resumed.position(i)[a]);
      ASSERT_EQ(engine.velocity(i)[a], resumed.velocity(i)[a]);
    }
  EXPECT_EQ(engine.tally().energy_loss_collisions, resumed.tally().energy_loss_collisions);
  engine.synchronise();
  const double lost = engine.tally().energy_loss_collisions;
  EXPECT_GT(lost, 0.5 * start_energy);
  EXPECT_LT(std::abs(engine.kinetic_energy() - (start_energy - lost)), 1e-11 * start_energy);
  EXPECT_LT(std::max(worst_overlap, engine.max_overlap()), 1e-9);
}

TEST(Engine, BothStoragesRunTheSameTrajectory) {
  // The storage changes where a disk's state lives, not what is computed from it: on the
  // same cells the two make the same predictions in the same order, so they run the same
  // events bit for bit.
  auto arrays = make_engine(kPeriodicElastic, {{"particles.cell_size", "2"}, {"particles.storage", "arrays"}});
  auto lists = make_engine(kPeriodicElastic, {{"particles.cell_size", "2"}, {"particles.storage", "lists"}});
  for (int k = 0; k < 300000; ++k) arrays.step(), lists.step();
  ASSERT_EQ(arrays.time(), lists.time());
  for (std::int64_t i = 0; i < arrays.size(); ++i)
    for (int a = 0; a < kDim; ++a) ASSERT_EQ(arrays.position(i)[a], lists.position(i)[a]);
  EXPECT_EQ(arrays.tally().pair_collisions, lists.tally().pair_collisions);
  EXPECT_EQ(arrays.tally().cell_crossings, lists.tally().cell_crossings);
}

TEST(Engine, SameSeedSameRunOtherSeedOtherRun) {
  const std::string toml = "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\nalpha_w = 0.7\n";
  auto a = make_engine(toml), b = make_engine(toml), c = make_engine(toml, {{"particles.seed", "2"}});
  for (int k = 0; k < 100000; ++k) a.step(), b.step(), c.step();
  EXPECT_EQ(a.kinetic_energy(), b.kinetic_energy());
  EXPECT_NE(a.kinetic_energy(), c.kinetic_energy());
}

TEST(Engine, InelasticCollapseIsDetectedAndTheTcModelAvoidsIt) {
  const std::string toml =
      "[physics]\nL_sigma = 40\nN = 500\nalpha = 0.05\n[walls]\nx = \"periodic\"\ny = \"periodic\"\n";
  auto collapsing = make_engine(toml);
  EXPECT_THROW(
      {
        while (collapsing.tally().pair_collisions < 2000000) collapsing.step();
      },
      RuntimeFailure);
  auto tc = make_engine(toml, {{"particles.tc_time", "1e-4"}});
  EXPECT_NO_THROW({
    while (tc.tally().pair_collisions < 200000) tc.step();
  });
  EXPECT_LT(tc.max_overlap(), 1e-9);
}

TEST(Engine, RejectsAPeriodicBoxTooSmallForItsCells) {
  EXPECT_THROW(make_engine("[physics]\nL_sigma = 2.5\nN = 1\nalpha = 1\n[walls]\nx = \"periodic\"\n"),
               InputError);
}

TEST(Engine, RejectsMoreDisksThanItsStorageAddresses) {
  EXPECT_THROW(make_engine("[physics]\nL_sigma = 1e5\nN = 50000001\nalpha = 1\n"), InputError);
}

}  // namespace
