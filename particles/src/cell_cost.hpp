#pragma once
// The engine's cost model: the expected work of a grid of neighbour cells, from how many
// disks share each disk's cell, how fast the disks move and how often their velocities
// change, at each storage's prices; it chooses the cell side and the storage at start and
// whenever the engine re-chooses them (engine.cpp, adapt_grid). Outside the event loop.
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "zerog/particles/engine.hpp"

namespace zerog::particles::cell_cost {

/// base^exponent in integers (cells of a grid, neighbours of a cell).
constexpr int ipow(int base, int exponent) {
  int p = 1;
  for (int k = 0; k < exponent; ++k) p *= base;
  return p;
}

/// Cells of at most this many disks are scanned inline, without the vector kernel.
inline constexpr std::int32_t kScalarScan = 2;
/// A disk leaves its cell only once it is this fraction of (side - sigma) past the cell's
/// edge: a disk near an edge no longer crosses back and forth. Below 1/2, disks of cells
/// that are not neighbours stay more than sigma apart, so 3^d cells still hold every
/// possible partner.
inline constexpr double kSkinFraction = 0.4;
/// At most this many cells per disk in arrays (the model's occupancy table has one slot a cell).
inline constexpr double kMaxCellsPerDisk = 128;
/// Candidate sides step by this factor; a re-choice changes the grid only if the model
/// expects a gain of more than kAdaptGain.
inline constexpr double kAdaptStep = 1.1, kAdaptGain = 0.1;

/// Cost model of the cell size and storage. Prices of arrays: an event's fixed cost (queue
/// update, boundary time, state update, a crossing's move between cells), a cell visit, one
/// inline (scalar) prediction, a kernel call and its padding to whole blocks, each slot 1.
/// Prices of lists: a pair event's and a crossing's fixed costs (relinking included), a
/// cell visit (its list head, often a mispredicted branch), one prediction (a disk's record).
struct ArraysPrices {
  double event, visit, scalar_prediction, kernel_call, kernel_padding;
};
struct ListsPrices {
  double event, crossing, visit, prediction;
};
/// The side in arrays: fitted to instruction counts of bench/engine_bench over cell sides, in
/// kernel predictions; it picks 78 sigma at packing fraction 1e-3 (best measured ~90, flat)
/// and 2.5 sigma at 0.1 (best measured 2-2.5).
inline constexpr ArraysPrices kArraysWork{43, 1, 4, 3, 2};
/// Arrays against lists: fitted to the measured times per collision of bench/engine_bench
/// (a), (c), (e) and of elastic periodic gases at packing fractions 0.02 and 0.005 over cell
/// sides 1.05 to 138 sigma, each storage, in units of about 2 ns (a kernel slot's cost, held
/// there: free, the fit makes it 0.5 ns). The fit cannot tell a pair event's fixed cost in
/// lists from its nine visits and puts it in the visits; (b), whose 220 disks stay in the
/// core's cache, is left out of the lists' fit. 14 % and 6 % rms; docs/particles.md.
inline constexpr ArraysPrices kArraysTime{75.1, 8.3, 8.6, 0, 2};
inline constexpr ListsPrices kListsTime{0, 23.0, 17.3, 4.6};

/// The gas as the model sees it: each disk's position, |v_x| + |v_y| and rate of velocity
/// changes, in a box of side L.
struct Gas {
  std::vector<Vec> positions;
  std::vector<double> speeds, rates;
  double L = 0;
};

/// The grid of least expected time among sides fewest to most (in steps of kAdaptStep) that
/// `allowed` admits: each storage's best side (arrays by their work, lists by their time),
/// then the storage of the shorter time. With `present`, that grid unless the best is
/// expected to be more than kAdaptGain cheaper. Nothing if no side is allowed.
std::optional<CellGrid> choose_grid(const Gas& gas, int fewest, int most,
                                    const std::function<bool(int, CellStorage)>& allowed,
                                    const std::optional<CellGrid>& present);

}  // namespace zerog::particles::cell_cost
