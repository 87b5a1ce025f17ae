#pragma once
// The unknowns each continuum model publishes: the one definition of a grid's layout (its
// field numbers), of where each unknown lives on the staggered grid, how it mirrors, what
// its row of the mass matrix holds and how a start is read for it. Everything outside the
// models' row code (mass, start, stability sectors, outputs, tests) goes through this table.
#include <array>
#include <span>
#include <string_view>

namespace zerog::continuum {

/// Where an unknown of cell (i, j) lives: the cell's centre, its left (x-) face, its bottom
/// (y-) face or its bottom-left corner. A face or corner on a wall holds its wall condition.
enum class Position { centre, x_face, y_face, corner };
/// Whether an unknown at `p` sits on the grid line x_i (x-faces, corners) rather than at
/// x_{i+1/2}; likewise on y_j.
constexpr bool on_x_line(Position p) { return p == Position::x_face || p == Position::corner; }
constexpr bool on_y_line(Position p) { return p == Position::y_face || p == Position::corner; }

/// The row of B (B dq/dt = F) off the walls: 1, or n at the unknown's position (the mean of
/// the cells beside a face). On a wall face or corner B is 0: the row holds its condition.
enum class MassEntry { one, density };

/// How `--start` reads an unknown from the fields of a flow.h5: factor (field - minus), per
/// particle (divided by the box mean of n) when `per_mean_density`.
struct StartSource {
  const char* field;
  const char* minus = nullptr;
  double factor = 1;
  bool per_mean_density = false;
};

struct Unknown {
  const char* name;
  Position position;
  std::array<double, 2> mirror;  ///< its sign under x -> Lx - x and under y -> Ly - y
  MassEntry mass;
  StartSource start;
};

/// Navier-Stokes: n, u, T.
inline constexpr std::array<Unknown, 4> navier_stokes_unknowns{{
    {"n", Position::centre, {1, 1}, MassEntry::one, {"n", nullptr, 1, true}},
    {"u_x", Position::x_face, {-1, 1}, MassEntry::density, {"u_x"}},
    {"u_y", Position::y_face, {1, -1}, MassEntry::density, {"u_y"}},
    {"T", Position::centre, {1, 1}, MassEntry::density, {"T"}},
}};

/// Grad13 and R13: those of Navier-Stokes, then sigma_xx = -sigma_yy, sigma_xy and q.
inline constexpr std::array<Unknown, 8> thirteen_moment_unknowns{{
    navier_stokes_unknowns[0],
    navier_stokes_unknowns[1],
    navier_stokes_unknowns[2],
    navier_stokes_unknowns[3],
    {"sigma_xx", Position::centre, {1, 1}, MassEntry::one, {"P_xx", "P_yy", 0.5, true}},
    {"sigma_xy", Position::corner, {-1, -1}, MassEntry::one, {"P_xy", nullptr, 1, true}},
    {"q_x", Position::x_face, {-1, 1}, MassEntry::one, {"q_x", nullptr, 1, true}},
    {"q_y", Position::y_face, {1, -1}, MassEntry::one, {"q_y", nullptr, 1, true}},
}};

/// The field number of `name` in `unknowns`, -1 if absent (constexpr: the models' indices).
constexpr int find_field(std::span<const Unknown> unknowns, std::string_view name) {
  for (std::size_t f = 0; f < unknowns.size(); ++f)
    if (name == unknowns[f].name) return static_cast<int>(f);
  return -1;
}

/// The field number of `name`, which `unknowns` must have (a compile error in a constant
/// expression otherwise).
constexpr int field_of(std::span<const Unknown> unknowns, std::string_view name) {
  const int f = find_field(unknowns, name);
  if (f < 0) throw "no such unknown";
  return f;
}

}  // namespace zerog::continuum
