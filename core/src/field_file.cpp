#include "zerog/core/field_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <string_view>

#include <fmt/format.h>
#include <hdf5.h>

#include "zerog/core/errors.hpp"
#include "zerog/core/output.hpp"
#include "zerog/core/version.hpp"

namespace zerog {
namespace fs = std::filesystem;
namespace {

/// Why the last HDF5 call failed: the operating system's reason where there is one (a full
/// disk, a file size limit; HDF5's file driver puts errno's text in its message as
/// "error message = '...'"), else the innermost message of HDF5's error stack.
std::string hdf5_reason() {
  struct Found {
    std::string os, innermost;
  } found;
  auto visit = [](unsigned depth, const H5E_error2_t* error, void* data) -> herr_t {
    auto& f = *static_cast<Found*>(data);
    const std::string text = error->desc ? error->desc : "";
    if (depth == 0) f.innermost = text;
    constexpr std::string_view marker = "error message = '";
    if (const auto at = text.find(marker); at != std::string::npos && f.os.empty()) {
      const auto begin = at + marker.size();
      f.os = text.substr(begin, text.find('\'', begin) - begin);
    }
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, visit, &found);
  const std::string& reason = found.os.empty() ? found.innermost : found.os;
  return reason.empty() ? "" : " (" + reason + ")";
}

[[noreturn]] void fail(const std::string& what) { throw RuntimeFailure("HDF5: cannot " + what + hdf5_reason()); }

/// Owns one HDF5 identifier and closes it with the matching call.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t), const std::string& what) : id_(id), close_(close) {
    if (id_ < 0) fail(what);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { close_(id_); }
  operator hid_t() const { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void check(herr_t status, const std::string& what) {
  if (status < 0) fail(what);
}

/// A variable-length UTF-8 string: h5py (and so zerog.load) reads it as str, not bytes.
void write_string_attribute(hid_t target, const std::string& name, const std::string& text) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "copy a string type");
  check(H5Tset_size(type, H5T_VARIABLE), "size a string");
  check(H5Tset_cset(type, H5T_CSET_UTF8), "set a character set");
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "create a scalar space");
  Handle attribute(H5Acreate2(target, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                   H5Aclose, "create attribute " + name);
  const char* data = text.c_str();
  check(H5Awrite(attribute, type, &data), "write attribute " + name);
}

void write_double_attribute(hid_t target, const std::string& name, double value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "create a scalar space");
  Handle attribute(H5Acreate2(target, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT),
                   H5Aclose, "create attribute " + name);
  check(H5Awrite(attribute, H5T_NATIVE_DOUBLE, &value), "write attribute " + name);
}

std::string read_string_attribute(hid_t target, const std::string& name) {
  Handle attribute(H5Aopen(target, name.c_str(), H5P_DEFAULT), H5Aclose, "open attribute " + name);
  Handle type(H5Aget_type(attribute), H5Tclose, "read the type of " + name);
  if (H5Tget_class(type) != H5T_STRING) throw RuntimeFailure(fmt::format("attribute '{}' is not a string", name));
  if (H5Tis_variable_str(type) > 0) {
    Handle memory(H5Tcopy(H5T_C_S1), H5Tclose, "copy a string type");
    check(H5Tset_size(memory, H5T_VARIABLE), "size a string");
    check(H5Tset_cset(memory, H5Tget_cset(type)), "set a character set");
    char* data = nullptr;
    check(H5Aread(attribute, memory, &data), "read attribute " + name);
    std::string text = data ? data : "";
    H5free_memory(data);
    return text;
  }
  std::string text(H5Tget_size(type), '\0');  // a fixed-length string, as other writers make
  Handle memory(H5Tcopy(H5T_C_S1), H5Tclose, "copy a string type");
  check(H5Tset_size(memory, text.size()), "size a string");
  check(H5Tset_cset(memory, H5Tget_cset(type)), "set a character set");
  check(H5Aread(attribute, memory, text.data()), "read attribute " + name);
  while (!text.empty() && text.back() == '\0') text.pop_back();
  return text;
}

void write_dataset(hid_t parent, const std::string& name, const std::vector<double>& data,
                   std::vector<hsize_t> dims) {
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose,
               "create a data space");
  Handle set(H5Dcreate2(parent, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT,
                        H5P_DEFAULT),
             H5Dclose, "create dataset " + name);
  check(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
        "write dataset " + name);
}

/// The dataset's values; RuntimeFailure before allocating if it holds other than `expected`
/// (or, with expected = 0, more than `most`) values: a damaged size allocates nothing.
std::vector<double> read_dataset(hid_t parent, const std::string& name, std::size_t expected, std::size_t most = 0) {
  Handle set(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose, "open dataset " + name);
  Handle space(H5Dget_space(set), H5Sclose, "read the space of " + name);
  const hssize_t points = H5Sget_simple_extent_npoints(space);
  if (points < 0 || (expected > 0 && static_cast<std::size_t>(points) != expected) ||
      (expected == 0 && static_cast<std::size_t>(points) > most))
    throw RuntimeFailure(fmt::format("'{}' has {} values where {} are expected", name, points,
                                     expected > 0 ? std::to_string(expected) : fmt::format("at most {}", most)));
  std::vector<double> data(static_cast<std::size_t>(points));
  check(H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
        "read dataset " + name);
  return data;
}

void flatten_scalars(const nlohmann::json& value, const std::string& prefix, hid_t target) {
  for (const auto& [key, item] : value.items()) {
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    if (item.is_object()) flatten_scalars(item, name, target);
    else if (item.is_number()) write_double_attribute(target, name, item.get<double>());
    else if (item.is_string()) write_string_attribute(target, name, item.get<std::string>());
    else if (item.is_boolean()) write_double_attribute(target, name, item.get<bool>() ? 1.0 : 0.0);
  }
}

/// The vectors of a field set, for ParaView's glyphs and streamlines: every pair NAME_x /
/// NAME_y (u_x and u_y give u; u_x_sym and u_y_sym give u_sym; a mode's ux_re and uy_re
/// give u_re), as (vector name, x component, y component).
struct VectorField {
  std::string name;
  const Field *x, *y;
};
std::vector<VectorField> vector_fields(const FieldSet& set) {
  std::vector<VectorField> vectors;
  for (const auto& f : set.fields) {
    for (const std::string_view marker : {"_x", "ux"}) {
      const auto at = f.name.find(marker);
      const auto after = at + marker.size();
      if (at == std::string::npos || (after < f.name.size() && f.name[after] != '_')) continue;
      std::string partner = f.name, name = f.name;
      partner[at + 1] = 'y';
      name.erase(marker == "_x" ? at : at + 1, marker == "_x" ? 2 : 1);
      if (const Field* y = set.find(partner)) vectors.push_back({name, &f, y});
      break;
    }
  }
  return vectors;
}

std::string xdmf_text(const std::string& h5_name, const FieldSet& set) {
  const auto& g = set.grid;
  auto item = [&](const std::string& dims, const std::string& dataset) {
    return fmt::format("<DataItem Dimensions=\"{}\" NumberType=\"Float\" Precision=\"8\" "
                       "Format=\"HDF\">{}:{}</DataItem>", dims, h5_name, dataset);
  };
  std::string text = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
                     "  <Grid Name=\"fields\" GridType=\"Uniform\">\n";
  text += fmt::format("   <Topology TopologyType=\"2DRectMesh\" Dimensions=\"{} {}\"/>\n", g.ny + 1, g.nx + 1);
  text += "   <Geometry GeometryType=\"VXVY\">\n    " +
          item(std::to_string(g.nx + 1), "/grid/x_edges_lambda") + "\n    " +
          item(std::to_string(g.ny + 1), "/grid/y_edges_lambda") + "\n   </Geometry>\n";
  const std::string dims = fmt::format("{} {}", g.ny, g.nx);
  for (const auto& f : set.fields) {
    for (bool is_error : {false, true}) {
      if (is_error && f.error.empty()) continue;
      const std::string name = is_error ? f.name + "_err" : f.name;
      text += fmt::format("   <Attribute Name=\"{}\" AttributeType=\"Scalar\" Center=\"Cell\">\n    {}\n   </Attribute>\n",
                          name, item(dims, "/fields/" + name));
    }
  }
  for (const auto& v : vector_fields(set))
    text += fmt::format("   <Attribute Name=\"{}\" AttributeType=\"Vector\" Center=\"Cell\">\n    {}\n   </Attribute>\n",
                        v.name, item(dims + " 3", "/vectors/" + v.name));
  return text + "  </Grid>\n </Domain>\n</Xdmf>\n";
}

}  // namespace

bool FieldGrid::in_bulk(int i, int j) const {
  const double margin = std::min(lambda_sigma, 0.25 * std::min(Lx_sigma, Ly_sigma));
  const double x = (i + 0.5) * dx(), y = (j + 0.5) * dy();
  return x > margin && y > margin && Lx_sigma - x > margin && Ly_sigma - y > margin;
}

std::vector<double> FieldGrid::centres(int axis, double unit_sigma) const {
  const int n = axis == 0 ? nx : ny;
  const double h = (axis == 0 ? dx() : dy()) / unit_sigma;
  std::vector<double> x(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) x[i] = (i + 0.5) * h;
  return x;
}

std::vector<double> FieldGrid::edges(int axis, double unit_sigma) const {
  const int n = axis == 0 ? nx : ny;
  const double h = (axis == 0 ? dx() : dy()) / unit_sigma;
  std::vector<double> x(static_cast<std::size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) x[i] = i * h;
  return x;
}

std::vector<double> average_onto(const FieldGrid& from, const std::vector<double>& values, const FieldGrid& to) {
  auto overlap = [](double a0, double a1, double b0, double b1) { return std::max(0.0, std::min(a1, b1) - std::max(a0, b0)); };
  std::vector<double> out(to.cells(), 0.0), weight(to.cells(), 0.0);
  for (int j = 0; j < from.ny; ++j)
    for (int i = 0; i < from.nx; ++i)
      for (int J = 0; J < to.ny; ++J) {
        const double wy = overlap(j * from.dy(), (j + 1) * from.dy(), J * to.dy(), (J + 1) * to.dy());
        if (wy <= 0) continue;
        for (int I = 0; I < to.nx; ++I) {
          const double w = wy * overlap(i * from.dx(), (i + 1) * from.dx(), I * to.dx(), (I + 1) * to.dx());
          if (w <= 0) continue;
          out[to.index(I, J)] += w * values[from.index(i, j)];
          weight[to.index(I, J)] += w;
        }
      }
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = weight[k] > 0 ? out[k] / weight[k] : 0.0;
  return out;
}

const Field* FieldSet::find(const std::string& name) const {
  for (const auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

/// zerog reports HDF5 failures itself, as one message; HDF5's own stack dump is noise.
static void silence_hdf5_error_stack() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

/// Writes an HDF5 file atomically: HDF5 builds it in memory (the core driver, no backing
/// store) and the bytes go to disk with ordinary I/O. A full disk is then reported with
/// the system's reason, and HDF5 never holds a file it cannot flush (HDF5 1.10 crashes at
/// exit on one).
static void write_hdf5_atomically(const fs::path& path, const std::function<void(hid_t)>& fill) {
  silence_hdf5_error_stack();
  write_atomically(path, [&](const fs::path& temporary) {
    std::vector<char> image;
    {
      Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "create file access properties");
      check(H5Pset_fapl_core(access, 1 << 20, false), "build " + path.string() + " in memory");
      Handle file(H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access), H5Fclose,
                  "create " + path.string());
      fill(file);
      check(H5Fflush(file, H5F_SCOPE_GLOBAL), "flush " + path.string());
      const ssize_t size = H5Fget_file_image(file, nullptr, 0);
      if (size < 0) fail("take the image of " + path.string());
      image.resize(static_cast<std::size_t>(size));
      if (H5Fget_file_image(file, image.data(), image.size()) < 0) fail("take the image of " + path.string());
    }
    write_bytes(temporary, std::string_view(image.data(), image.size()), path);
  });
}

void write_field_file(const fs::path& path, const FieldSet& set) {
  const auto& g = set.grid;
  for (const auto& f : set.fields) {
    if (f.value.size() != g.cells() || (!f.error.empty() && f.error.size() != g.cells()))
      throw InputError(fmt::format("field '{}' has {} values (errors: {}) on a {} x {} grid", f.name,
                                   f.value.size(), f.error.size(), g.nx, g.ny));
  }
  write_hdf5_atomically(path, [&](hid_t file) {
    write_string_attribute(file, "schema", kFieldSchema);
    write_string_attribute(file, "zerog_version", version());
    write_string_attribute(file, "parameters", set.parameters.dump());
    flatten_scalars(set.parameters, "", file);
    write_double_attribute(file, "grid.Lx_sigma", g.Lx_sigma);
    write_double_attribute(file, "grid.Ly_sigma", g.Ly_sigma);
    write_double_attribute(file, "grid.lambda_sigma", g.lambda_sigma);

    Handle grid(H5Gcreate2(file, "grid", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "create /grid");
    for (int axis = 0; axis < 2; ++axis) {
      const std::string a = axis == 0 ? "x" : "y";
      for (auto [unit, scale] : {std::pair{"sigma", 1.0}, std::pair{"lambda", g.lambda_sigma}}) {
        auto c = g.centres(axis, scale);
        auto e = g.edges(axis, scale);
        write_dataset(grid, fmt::format("{}_{}", a, unit), c, {c.size()});
        write_dataset(grid, fmt::format("{}_edges_{}", a, unit), e, {e.size()});
      }
    }
    Handle fields(H5Gcreate2(file, "fields", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                  "create /fields");
    const std::vector<hsize_t> dims{static_cast<hsize_t>(g.ny), static_cast<hsize_t>(g.nx)};
    for (const auto& f : set.fields) {
      write_dataset(fields, f.name, f.value, dims);
      {
        Handle d(H5Dopen2(fields, f.name.c_str(), H5P_DEFAULT), H5Dclose, "open " + f.name);
        write_string_attribute(d, "unit", f.unit);
      }
      if (!f.error.empty()) write_dataset(fields, f.name + "_err", f.error, dims);
    }
    if (const auto vectors = vector_fields(set); !vectors.empty()) {
      Handle group(H5Gcreate2(file, "vectors", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "create /vectors");
      for (const auto& v : vectors) {
        std::vector<double> xyz(3 * g.cells(), 0.0);  // ParaView's vectors have three components
        for (std::size_t k = 0; k < g.cells(); ++k) xyz[3 * k] = v.x->value[k], xyz[3 * k + 1] = v.y->value[k];
        write_dataset(group, v.name, xyz, {dims[0], dims[1], 3});
      }
    }
    if (!set.series.empty()) {
      Handle series(H5Gcreate2(file, "series", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "create /series");
      for (const auto& [name, values] : set.series) write_dataset(series, name, values, {values.size()});
    }
  });
  fs::path sidecar = path;
  sidecar.replace_extension(".xmf");
  write_text_atomically(sidecar, xdmf_text(path.filename().string(), set));
}

void write_configuration_file(const fs::path& path, const Configuration& configuration) {
  if (configuration.velocities.size() != configuration.positions.size() || configuration.positions.size() % 2 != 0)
    throw InputError(fmt::format("a configuration of {} position and {} velocity values", configuration.positions.size(),
                                 configuration.velocities.size()));
  write_hdf5_atomically(path, [&](hid_t file) {
    write_string_attribute(file, "schema", kConfigurationSchema);
    write_string_attribute(file, "zerog_version", version());
    write_string_attribute(file, "parameters", configuration.parameters.dump());
    write_double_attribute(file, "time", configuration.time);
    write_double_attribute(file, "pair_collisions", configuration.pair_collisions);
    write_double_attribute(file, "N", static_cast<double>(configuration.disks()));
    write_double_attribute(file, "L_sigma", configuration.L_sigma);
    const std::vector<hsize_t> dims{configuration.disks(), 2};
    write_dataset(file, "positions", configuration.positions, dims);
    write_dataset(file, "velocities", configuration.velocities, dims);
  });
}

Configuration read_configuration_file(const fs::path& path, std::size_t most_disks) {
  silence_hdf5_error_stack();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(fmt::format("{}: no such configuration file", path.string()));
  if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(fmt::format("{}: not an HDF5 file", path.string()));
  try {
    Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "open " + path.string());
    if (read_string_attribute(file, "schema") != kConfigurationSchema)
      throw RuntimeFailure(fmt::format("not a {} file", kConfigurationSchema));
    Configuration c;
    c.parameters = nlohmann::json::parse(read_string_attribute(file, "parameters"), nullptr, false);
    if (c.parameters.is_discarded()) throw RuntimeFailure("its 'parameters' attribute is not JSON");
    auto read_double = [&](const char* name) {
      Handle a(H5Aopen(file, name, H5P_DEFAULT), H5Aclose, std::string("open attribute ") + name);
      double v = 0;
      check(H5Aread(a, H5T_NATIVE_DOUBLE, &v), std::string("read attribute ") + name);
      return v;
    };
    c.time = read_double("time");
    c.pair_collisions = read_double("pair_collisions");
    c.L_sigma = read_double("L_sigma");
    c.positions = read_dataset(file, "positions", 0, 2 * most_disks);
    c.velocities = read_dataset(file, "velocities", c.positions.size());
    const bool finite = std::all_of(c.positions.begin(), c.positions.end(), [](double x) { return std::isfinite(x); }) &&
                        std::all_of(c.velocities.begin(), c.velocities.end(), [](double x) { return std::isfinite(x); });
    if (c.positions.size() % 2 != 0 || c.positions.empty() || !finite || !(c.L_sigma > 0) || !std::isfinite(c.time))
      throw RuntimeFailure(fmt::format("{} position values (two a disk, finite), box side {}, time {}", c.positions.size(),
                                       c.L_sigma, c.time));
    return c;
  } catch (const RuntimeFailure& e) {
    throw InputError(fmt::format("{}: not a usable configuration ({})", path.string(), e.what()));
  }
}

void write_table_file(const fs::path& path, const nlohmann::json& attributes,
                      const std::vector<std::pair<std::string, std::vector<double>>>& columns) {
  write_hdf5_atomically(path, [&](hid_t file) {
    write_string_attribute(file, "schema", "zerog-table-1");
    write_string_attribute(file, "zerog_version", version());
    write_string_attribute(file, "attributes", attributes.dump());
    Handle group(H5Gcreate2(file, "columns", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "create /columns");
    for (const auto& [name, values] : columns) write_dataset(group, name, values, {values.size()});
  });
}

namespace {

FieldSet read_field_file_contents(const fs::path& path) {
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "open " + path.string());
  if (read_string_attribute(file, "schema") != kFieldSchema)
    throw InputError(fmt::format("{}: not a {} field file", path.string(), kFieldSchema));
  FieldSet set;
  try {
    set.parameters = nlohmann::json::parse(read_string_attribute(file, "parameters"));
  } catch (const nlohmann::json::exception& e) {
    throw RuntimeFailure(fmt::format("its 'parameters' attribute is not JSON: {}", e.what()));
  }
  constexpr std::size_t kMostCells = 65536;  // a side
  const auto x = read_dataset(file, "/grid/x_sigma", 0, kMostCells);
  const auto y = read_dataset(file, "/grid/y_sigma", 0, kMostCells);
  auto read_double = [&](const char* name) {
    Handle a(H5Aopen(file, name, H5P_DEFAULT), H5Aclose, std::string("open attribute ") + name);
    double v = 0;
    check(H5Aread(a, H5T_NATIVE_DOUBLE, &v), std::string("read attribute ") + name);
    return v;
  };
  set.grid = {static_cast<int>(x.size()), static_cast<int>(y.size()), read_double("grid.Lx_sigma"),
              read_double("grid.Ly_sigma"), read_double("grid.lambda_sigma")};
  const auto& g = set.grid;
  if (x.empty() || y.empty() || !(g.Lx_sigma > 0) || !(g.Ly_sigma > 0) ||
      !(g.lambda_sigma > 0) || !std::isfinite(g.Lx_sigma + g.Ly_sigma + g.lambda_sigma))
    throw RuntimeFailure(fmt::format("its grid ({} x {} cells, {} x {} sigma, lambda {} sigma) is not a grid", x.size(),
                                     y.size(), g.Lx_sigma, g.Ly_sigma, g.lambda_sigma));
  Handle fields(H5Gopen2(file, "fields", H5P_DEFAULT), H5Gclose, "open /fields");
  hsize_t count = 0;
  check(H5Gget_num_objs(fields, &count), "count /fields");
  std::vector<std::string> names;
  for (hsize_t i = 0; i < count; ++i) {
    std::string name(static_cast<std::size_t>(H5Gget_objname_by_idx(fields, i, nullptr, 0)), '\0');
    H5Gget_objname_by_idx(fields, i, name.data(), name.size() + 1);
    names.push_back(name);
  }
  for (const auto& name : names) {
    if (name.size() > 4 && name.ends_with("_err")) continue;
    Field f{name, "", read_dataset(fields, name, g.cells()), {}};
    {
      Handle d(H5Dopen2(fields, name.c_str(), H5P_DEFAULT), H5Dclose, "open " + name);
      f.unit = read_string_attribute(d, "unit");
    }
    if (std::find(names.begin(), names.end(), name + "_err") != names.end())
      f.error = read_dataset(fields, name + "_err", g.cells());
    set.fields.push_back(std::move(f));
  }
  if (H5Lexists(file, "series", H5P_DEFAULT) > 0) {
    Handle series(H5Gopen2(file, "series", H5P_DEFAULT), H5Gclose, "open /series");
    hsize_t entries = 0;
    check(H5Gget_num_objs(series, &entries), "count /series");
    constexpr std::size_t kMostSeriesValues = std::size_t{1} << 28;  // 2 GB: a damaged size allocates nothing
    for (hsize_t i = 0; i < entries; ++i) {
      std::string name(static_cast<std::size_t>(H5Gget_objname_by_idx(series, i, nullptr, 0)), '\0');
      H5Gget_objname_by_idx(series, i, name.data(), name.size() + 1);
      set.series.emplace_back(name, read_dataset(series, name, 0, kMostSeriesValues));
    }
  }
  return set;
}

}  // namespace

FieldSet read_field_file(const fs::path& path) {
  silence_hdf5_error_stack();
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(fmt::format("{}: no such field file", path.string()));
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw InputError(fmt::format("{}: not an HDF5 file", path.string()));
  // A file that is HDF5 but cannot be read through is an input as damaged as one that is not
  // HDF5 at all: exit 2 for both, with what failed.
  try {
    return read_field_file_contents(path);
  } catch (const RuntimeFailure& e) {
    throw InputError(fmt::format("{}: a damaged field file ({}); write it again with the command that made it",
                                 path.string(), e.what()));
  }
}

}  // namespace zerog
