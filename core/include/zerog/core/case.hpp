#pragma once
// The description of one physical system and of how each engine treats it, loaded from a
// TOML case file. Every key is typed and range-checked here, in one place; derived
// quantities (N, L, lambda, Knudsen number) are computed here and nowhere else.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace zerog {

/// What a pair of opposite walls does to a disk that hits it.
enum class WallKind {
  thermal,    ///< re-emits with the flux-weighted Maxwellian at the wall temperature
  inelastic,  ///< normal velocity reversed and multiplied by alpha_w, tangential kept
  elastic,    ///< specular reflection
  periodic,   ///< no wall: the opposite side is glued on
};
std::string_view to_string(WallKind kind);

struct PhysicsSettings {
  double alpha = 1.0;    ///< particle-particle normal restitution, 0 < alpha <= 1
  double alpha_w = 1.0;  ///< sidewall restitution, 0 <= alpha_w <= 1
  double T_wall = 1.0;   ///< thermal wall temperature (the temperature unit T0)
  double T_bottom = 1.0;
  double T_top = 1.0;
  double gravity = 0.0;  ///< acceleration along -y, in sigma / tau^2
};

struct WallSettings {
  WallKind x = WallKind::inelastic;  ///< left and right walls
  WallKind y = WallKind::thermal;    ///< bottom and top walls
};

/// A run length: collisions per particle, or simulated time in tau.
struct RunLength {
  enum class Unit { collisions_per_particle, time };
  Unit unit = Unit::collisions_per_particle;
  double value = 0.0;
};

struct ParticleSettings {
  std::uint64_t seed = 1;
  RunLength warmup{RunLength::Unit::collisions_per_particle, 200.0};
  RunLength sample{RunLength::Unit::collisions_per_particle, 1000.0};
  std::array<int, 2> grid{16, 16};      ///< bins for the hydrodynamic fields [nx, ny]
  double checkpoint_interval = 600.0;   ///< wall-clock seconds between checkpoints, 0 = never
  double tc_time = 0.0;                 ///< TC-model duration in tau (0 = off)
  double cell_size = 0.0;               ///< neighbour-cell side in sigma (0 = the engine's cost model)
  std::string storage = "auto";         ///< how cells hold their disks: "auto", "arrays" or "lists"
  double sample_interval = 0.0;         ///< tau between field snapshots (0 = half a mean free time)
};

/// How the continuum treats the walls: the wall temperature imposed on the gas and no slip
/// at thermal walls (fixed), or the conditions derived from the half-range moments of the
/// particles' own wall rules: temperature jump, slip and thermal creep at thermal walls, the
/// first-Sonine energy loss at inelastic ones (kinetic; docs/continuum.md).
enum class ContinuumWalls { fixed, kinetic };
std::string_view to_string(ContinuumWalls walls);

/// The smallest continuum grid side: the wall closures reach three cells inward.
inline constexpr int kMinContinuumCells = 4;

struct ContinuumSettings {
  std::array<int, 2> grid{64, 64};
  std::string sonine = "standard";
  std::string model = "navier-stokes";  ///< or "grad13", "r13"
  ContinuumWalls walls = ContinuumWalls::fixed;
};

/// Quantities that follow from the physics keys; N is the integer actually simulated.
struct DerivedQuantities {
  std::int64_t N = 0;
  double L_sigma = 0.0;           ///< box side in sigma
  double number_density = 0.0;    ///< N / L^2 in sigma^-2
  double packing_fraction = 0.0;  ///< N pi sigma^2 / (4 L^2), with the integer N
  double lambda_sigma = 0.0;      ///< mean free path 1 / (2 sqrt(pi) n sigma) at that N
  double L_over_lambda = 0.0;
  double knudsen = 0.0;           ///< lambda / L
};

struct Case {
  std::string source;  ///< file name (or "<string>") for messages
  PhysicsSettings physics;
  WallSettings walls;
  ParticleSettings particles;
  ContinuumSettings continuum;
  DerivedQuantities derived;
  nlohmann::json parameters;  ///< every key after defaults and overrides, for outputs
};

/// One `--set KEY=VALUE` override: a dotted key path and a TOML value (bare words are
/// taken as strings, so `walls.x=periodic` works without quotes).
struct Override {
  std::string key;
  std::string value;
};
Override parse_override(std::string_view text);

/// Loads, overrides, validates and derives. Throws InputError naming the key, the value
/// and what is accepted.
Case load_case(const std::filesystem::path& file, const std::vector<Override>& overrides = {});
Case parse_case(std::string_view text, std::string source, const std::vector<Override>& overrides = {});

/// The derived quantities as the JSON object `zerog check --json` prints.
nlohmann::json derived_json(const Case& c);

/// Largest packing fraction of equal disks (hexagonal packing), pi / (2 sqrt 3).
inline constexpr double kMaxPackingFraction = 0.90689968211710892;

}  // namespace zerog
