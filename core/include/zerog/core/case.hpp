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

#include "zerog/core/continuum_models.hpp"
#include "zerog/core/errors.hpp"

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
  /// The bottom and top walls' velocities along x, in sqrt(T0/m): thermal walls that move
  /// along themselves (Couette flow). Recorded in the parameters only when not zero.
  double U_bottom = 0.0, U_top = 0.0;
  /// The relative amplitude of a temperature wave along the bottom and top walls: a thermal
  /// wall at T_w emits at T_w (1 + T_wave cos(2 pi x / L)) (thermal creep). Recorded in the
  /// parameters only when not zero.
  double T_wave = 0.0;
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
  std::string start_from;               ///< a configuration file (zerog-configuration-1) to start from, or ""
  int configuration_every = 0;          ///< a configuration every K field snapshots (0 = the final one only)
  double log_interval = 0.0;            ///< tau between rows of thermo.csv (0 = ten mean free times)
};

/// How the continuum treats the walls: the wall temperature imposed on the gas and no slip
/// at thermal walls (fixed), or the conditions derived from the half-range moments of the
/// particles' own wall rules: temperature jump, slip and thermal creep at thermal walls, the
/// first-Sonine energy loss at inelastic ones (kinetic; docs/continuum.md).
enum class ContinuumWalls { fixed, kinetic };
std::string_view to_string(ContinuumWalls walls);

/// Maxwell's temperature-jump, slip and thermal-creep coefficients of the kinetic thermal
/// walls in the Navier-Stokes limit of elastic disks: c = 4 sqrt(2 pi) / 3, zeta = sqrt(pi / 2)
/// and sigma_T = 1 (u_t = sigma_T (eta / (rho T)) dT/dt), what the conditions of
/// kinetic_walls.hpp give as derived (docs/continuum.md).
inline constexpr double kMaxwellJumpCoefficient = 3.3421710328413337;
inline constexpr double kMaxwellSlipCoefficient = 1.2533141373155001;
inline constexpr double kMaxwellCreepCoefficient = 1.0;
/// The jump and slip coefficients of elastic hard disks measured with the particle engine
/// (linear Fourier and Couette flows, replicas; docs/validation.md, "The wall coefficients
/// of elastic hard disks"): the continuum's defaults.
inline constexpr double kElasticDiskJumpCoefficient = 3.72;
inline constexpr double kElasticDiskSlipCoefficient = 1.39;
/// The thermal-creep coefficient of elastic hard disks measured with the particle engine
/// (walls with a temperature wave along them; docs/validation.md, "The thermal-creep
/// coefficient of elastic hard disks").
inline constexpr double kElasticDiskCreepCoefficient = 1.56;

/// The smallest continuum grid side: the wall closures reach three cells inward.
inline constexpr int kMinContinuumCells = 4;

struct ContinuumSettings {
  std::array<int, 2> grid{64, 64};
  std::string sonine = "standard";
  std::string model = "navier-stokes";  ///< a key of kContinuumModels (continuum_models.hpp)
  ContinuumWalls walls = ContinuumWalls::fixed;
  /// Kinetic walls: the temperature-jump, slip and thermal-creep coefficients of elastic disks
  /// the thermal walls' conditions give in the Navier-Stokes limit (T - T_w = c lambda_w dT/dn,
  /// u_t - U_w = zeta lambda_w du_t/dn + sigma_T (eta / (rho T)) dT/dt); by default the measured ones.
  double jump_coefficient = kElasticDiskJumpCoefficient, slip_coefficient = kElasticDiskSlipCoefficient;
  double creep_coefficient = kElasticDiskCreepCoefficient;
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

/// A key as given in the case (dotted) and its value as written, for the messages of rules
/// that act on the derived quantities.
struct GivenKey {
  std::string key;
  std::string value;
};

struct Case {
  std::string source;  ///< file name (or "<string>") for messages
  GivenKey size_key;   ///< physics.L_over_lambda or physics.L_sigma: what set the box side
  GivenKey count_key;  ///< physics.N or physics.packing_fraction: what set the number of disks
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

/// The largest case file read (case files are a few kB); larger files, and endless ones
/// such as /dev/zero, are refused after reading one byte more.
inline constexpr std::size_t kMaxCaseFileBytes = std::size_t{1} << 20;

/// Loads, overrides, validates and derives. Throws InputError naming the key, the value
/// and what is accepted. These are the rules every command applies; what a command needs
/// beyond them is `check_case_for` below.
Case load_case(const std::filesystem::path& file, const std::vector<Override>& overrides = {});
Case parse_case(std::string_view text, std::string source, const std::vector<Override>& overrides = {});

/// The derived quantities as the JSON object `zerog check --json` prints.
nlohmann::json derived_json(const Case& c);

/// Largest packing fraction of equal disks (hexagonal packing), pi / (2 sqrt 3).
inline constexpr double kMaxPackingFraction = 0.90689968211710892;

/// Bounds of the loader. Temperatures within three decades of T0 keep every ratio of two of
/// them below 1e6: the engine's collapse test (collisions 1e-9 mean free times apart at
/// T_wall) then does not fire on a gas heated by a hotter wall (at a ratio of 1e12 it did),
/// and sums of |v|^4 over disks and snapshots stay finite. N up to 2^53 is exact in double precision. The box side is
/// bounded in sigma whichever key gives it, so n and lambda stay finite.
inline constexpr double kMinTemperature = 1e-3, kMaxTemperature = 1e3;
inline constexpr double kMaxDiskCount = 9007199254740992.0;  // 2^53
/// A moving wall at most at the thermal speed of the hottest temperature accepted
/// (sqrt(1e3) = 31.6 sqrt(T0/m)): its emitted energies stay within the engine's checks.
inline constexpr double kMaxWallSpeed = 30;
/// A temperature wave along the thermal walls keeps their coldest point at a tenth of T_w.
inline constexpr double kMaxTemperatureWave = 0.9;
inline constexpr double kMaxBoxSigma = 1e12, kMaxBoxLambda = 1e12;

// ---------------------------------------------------------------------------------------
// What each command needs beyond the loader's rules: one place for the rules, which the
// commands apply (simulate, and through FlowProblem/BaseStateProblem::from_case the
// continuum commands) and `zerog check` applies all of.

/// The disks the particle engine takes (its cell arena is addressed with 32 bits); the
/// engine's own limit (particles/src/engine.cpp) is this one.
inline constexpr std::int64_t kMaxParticleDisks = 50'000'000;
/// A run's pair collisions are counted in 64 bits; 1e18 is 300 years at 1e8 a second.
inline constexpr double kMaxRunCollisions = 1e18;
/// Field snapshots a mean free time at most (the default interval takes 2.5): each visits
/// every disk, so faster sampling costs more than the dynamics and repeats the same state.
inline constexpr double kMaxSnapshotsPerFreeTime = 100;
/// The field sampler counts snapshots in an int.
inline constexpr double kMaxSnapshots = 1e9;

/// The commands that read a case, grouped by the rules they apply beyond the loader's.
enum class CaseUse {
  particles,     ///< simulate, onset, sweep: the particle engine and its field sampler
  base_state,    ///< basestate: the hydrostatic state (Navier-Stokes, fixed walls, no gravity)
  flow_problem,  ///< stability, threshold: FlowProblem::from_case, about a steady or homogeneous state
  steady_flow,   ///< flow: FlowProblem::from_case and an energy source for a steady state
};
inline constexpr CaseUse kCaseUses[] = {CaseUse::particles, CaseUse::base_state, CaseUse::flow_problem,
                                        CaseUse::steady_flow};
/// The commands of a use, for messages ("simulate, onset, sweep").
std::string_view commands_of(CaseUse use);

/// A use that does not treat this kind of system, though another command does (the base
/// state without gravity, a steady flow without a thermal wall): the command refuses it,
/// but the case is not invalid.
class OutOfScope : public InputError {
 public:
  using InputError::InputError;
};

/// What the resource rules compare their estimates with.
struct ResourceLimits {
  double memory_bytes = 0;  ///< the physical memory of this machine
  static ResourceLimits of_this_machine();
};

/// Order-of-magnitude memory of a use of the case, in bytes, with the formula in case.cpp.
double estimated_memory_bytes(const Case& c, CaseUse use);
/// Haff's time t_H of a gas that loses energy and that no thermal wall feeds: it cools as
/// T = T_wall / (1 + t / t_H)^2, t_H = 2 / zeta(T_wall), with zeta the collisions' chi nu0
/// zeta*(alpha) and the inelastic walls' loss from a uniform gas (an estimate where they
/// lose); infinity where the gas keeps its energy or a thermal wall feeds it.
double haff_time(const Case& c);

/// A particle run's phases in time and in collisions, through the collision frequency at the
/// reference temperature and, in a cooling gas, Haff's law (collisions a disk grow as
/// nu t_H ln(1 + t / t_H)).
struct RunEstimate {
  double haff_time = 0;                   ///< haff_time(c)
  double warmup_time = 0, end_time = 0;   ///< tau at the warmup's and the sample's end
  double warmup_collisions_per_disk = 0, collisions_per_disk = 0;  ///< by then
  double warmup_temperature = 1, final_temperature = 1;  ///< T / T_wall then (1 unless it cools)
};
RunEstimate estimated_run(const Case& c);

/// Field snapshots the particle sample phase takes: its length in tau (estimated_run) over
/// the interval.
double estimated_snapshots(const Case& c);
/// The interval between field snapshots: particles.sample_interval, or half a mean free
/// time at T_wall, lambda / <|v|> with <|v|> = sqrt(pi T_wall / 2).
double sample_interval(const Case& c);

/// The interval between rows of a run's time series (thermo.csv): particles.log_interval,
/// or ten mean free times at T_wall.
double log_interval(const Case& c);
/// Collision frequency of one disk, 2 sqrt(pi) n sigma sqrt(T/m), at the hottest thermal
/// wall in use (T_wall without thermal walls: the gas keeps its initial temperature).
double collision_frequency(const Case& c);

/// The continuum model and wall conditions as figures, reports and messages name them:
/// "R13, kinetic walls" (the model's label from kContinuumModels; an unknown key as it is).
std::string continuum_label(std::string_view model_key, std::string_view walls);
std::string continuum_label(const Case& c);

/// Throws InputError (OutOfScope where it applies) naming the key, the value and what is
/// accepted if `use` cannot run the case.
void check_case_for(const Case& c, CaseUse use, const ResourceLimits& limits = ResourceLimits::of_this_machine());

/// The continuum grid's least side for a model (kContinuumModels' least_cells_between_walls
/// across walls, kMinContinuumCells otherwise). Throws InputError.
void check_continuum_grid(const ContinuumModelInfo& model, const std::array<WallKind, 2>& walls, int nx, int ny);
/// A steady flow needs an energy source: a pair of thermal walls. Throws OutOfScope.
void check_flow_energy_source(std::string_view source, const std::array<WallKind, 2>& walls);

/// One use's verdict on a case: accepted (refusal empty), refused, or out of its scope.
struct CaseVerdict {
  CaseUse use;
  std::string refusal;
  bool out_of_scope = false;
};
/// What `zerog check` does after loading: every use's rules. Throws InputError listing
/// the commands that refuse the case and why, unless every refusal is one of scope.
std::vector<CaseVerdict> check_case(const Case& c, const ResourceLimits& limits = ResourceLimits::of_this_machine());

}  // namespace zerog
