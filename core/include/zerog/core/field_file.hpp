#pragma once
// The one field-file schema shared by particle and continuum outputs, so that either can
// be compared with the other bin by bin:
//   /                 attributes: schema, zerog_version, parameters (JSON), and every
//                     scalar parameter flattened as "section.key"
//   /grid/{x,y}_{sigma,lambda}          cell centres
//   /grid/{x,y}_edges_{sigma,lambda}    cell edges
//   /fields/NAME      [ny][nx] doubles, attribute "unit"
//   /fields/NAME_err  its standard error, when known
//   /series/NAME      1D doubles that are not on the grid (a spectrum, a flow's unknowns), when any
//   /vectors/NAME     [ny][nx][3] (x, y, 0) of every pair of fields NAME_x, NAME_y (u from
//                     u_x and u_y), for ParaView's glyphs and streamlines
// and an XDMF sidecar (same name, .xmf) so ParaView opens it, the vectors as vectors.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace zerog {

inline constexpr const char* kFieldSchema = "zerog-fields-1";

/// A regular grid of cells over the box [0, Lx] x [0, Ly] (lengths in sigma).
struct FieldGrid {
  int nx = 1, ny = 1;
  double Lx_sigma = 1.0, Ly_sigma = 1.0;
  double lambda_sigma = 1.0;  ///< mean free path, for the lambda-unit coordinates

  std::size_t cells() const { return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny); }
  std::size_t index(int i, int j) const { return static_cast<std::size_t>(j) * nx + i; }
  double dx() const { return Lx_sigma / nx; }
  double dy() const { return Ly_sigma / ny; }
  std::vector<double> centres(int axis, double unit_sigma = 1.0) const;
  /// The bulk region of comparisons: the bin's centre more than a mean free path from every
  /// wall (a quarter of the box in boxes smaller than four mean free paths).
  bool in_bulk(int i, int j) const;
  std::vector<double> edges(int axis, double unit_sigma = 1.0) const;
};

struct Field {
  std::string name;
  std::string unit;
  std::vector<double> value;  ///< row-major [ny][nx]
  std::vector<double> error;  ///< standard error, same layout; empty when unknown
};

struct FieldSet {
  FieldGrid grid;
  std::vector<Field> fields;
  nlohmann::json parameters = nlohmann::json::object();
  std::vector<std::pair<std::string, std::vector<double>>> series;

  const Field* find(const std::string& name) const;
};

/// Averages a field on `from` over the cells of `to` (same box), weighting by overlap area:
/// continuum fields onto particle bins.
std::vector<double> average_onto(const FieldGrid& from, const std::vector<double>& values, const FieldGrid& to);

/// Writes `path` (HDF5) and its .xmf sidecar, each atomically. Throws InputError on a
/// field whose size does not match the grid, RuntimeFailure on an HDF5 failure.
void write_field_file(const std::filesystem::path& path, const FieldSet& set);

FieldSet read_field_file(const std::filesystem::path& path);

/// The disks' state at one time: zerog-configuration-1, an HDF5 file with /positions and
/// /velocities ([N][2] doubles, in sigma and sqrt(T0/m)) and the attributes schema,
/// zerog_version, parameters (the case, JSON), time (tau), pair_collisions, N and L_sigma.
inline constexpr const char* kConfigurationSchema = "zerog-configuration-1";
struct Configuration {
  nlohmann::json parameters = nlohmann::json::object();
  double time = 0.0;
  double pair_collisions = 0.0;
  double L_sigma = 0.0;
  std::vector<double> positions, velocities;  ///< [N][2], row-major
  std::size_t disks() const { return positions.size() / 2; }
};

void write_configuration_file(const std::filesystem::path& path, const Configuration& configuration);

/// Reads a configuration; InputError naming the file for one that is missing, not of the
/// schema, damaged, or with values that are not finite (nothing is allocated beyond
/// `most_disks` disks).
Configuration read_configuration_file(const std::filesystem::path& path, std::size_t most_disks);

/// A table in HDF5, one row per item: /columns/NAME (1D doubles; booleans as 0/1), and the
/// attributes schema = "zerog-table-1", zerog_version and `attributes` (JSON), atomically.
void write_table_file(const std::filesystem::path& path, const nlohmann::json& attributes,
                      const std::vector<std::pair<std::string, std::vector<double>>>& columns);

}  // namespace zerog
