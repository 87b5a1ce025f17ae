#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <hdf5.h>

#include "zerog/core/errors.hpp"
#include "zerog/core/field_file.hpp"
#include "zerog/core/output.hpp"

namespace {
namespace fs = std::filesystem;

fs::path fresh_folder(const std::string& name) {
  const fs::path folder = fs::temp_directory_path() / ("zerog_test_" + name);
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

zerog::FieldSet example() {
  zerog::FieldSet set;
  set.grid = {3, 2, 30.0, 20.0, 5.0};
  set.fields.push_back({"T", "T0", {1, 2, 3, 4, 5, 6}, {0.1, 0.2, 0.3, 0.4, 0.5, 0.6}});
  set.fields.push_back({"n", "sigma^-2", {6, 5, 4, 3, 2, 1}, {}});
  set.parameters = {{"physics", {{"alpha", 0.9}, {"N", 220}}}, {"walls", {{"x", "inelastic"}}}};
  return set;
}

TEST(FieldFile, RoundTrip) {
  const auto folder = fresh_folder("roundtrip");
  const auto written = example();
  zerog::write_field_file(folder / "fields.h5", written);
  const auto read = zerog::read_field_file(folder / "fields.h5");
  EXPECT_EQ(read.grid.nx, 3);
  EXPECT_EQ(read.grid.ny, 2);
  EXPECT_EQ(read.grid.Lx_sigma, 30.0);
  EXPECT_EQ(read.grid.lambda_sigma, 5.0);
  EXPECT_EQ(read.parameters, written.parameters);
  ASSERT_EQ(read.fields.size(), 2u);
  const auto* T = read.find("T");
  ASSERT_NE(T, nullptr);
  EXPECT_EQ(T->value, written.fields[0].value);
  EXPECT_EQ(T->error, written.fields[0].error);
  EXPECT_EQ(T->unit, "T0");
  EXPECT_TRUE(read.find("n")->error.empty());
  std::ifstream xmf(folder / "fields.xmf");
  std::string text((std::istreambuf_iterator<char>(xmf)), {});
  EXPECT_NE(text.find("fields.h5:/fields/T_err"), std::string::npos);
  EXPECT_NE(text.find("Dimensions=\"3 4\""), std::string::npos);  // ny+1, nx+1 nodes
}

TEST(FieldFile, VelocityPairsAreVectorsForParaView) {
  // u_x, u_y and a mode's ux_re, uy_re become the vectors u and mode0_u_re, (x, y, 0) per
  // cell, named in the sidecar as vectors; P_xx and P_xy are no pair.
  const auto folder = fresh_folder("vectors");
  auto set = example();
  set.fields.push_back({"u_x", "sqrt(T0/m)", {1, 2, 3, 4, 5, 6}, {}});
  set.fields.push_back({"u_y", "sqrt(T0/m)", {-1, -2, -3, -4, -5, -6}, {}});
  set.fields.push_back({"mode0_ux_re", "1", {0, 0, 1, 0, 0, 0}, {}});
  set.fields.push_back({"mode0_uy_re", "1", {0, 0, 0, 0, 2, 0}, {}});
  set.fields.push_back({"P_xx", "T0 sigma^-2", {1, 1, 1, 1, 1, 1}, {}});
  set.fields.push_back({"P_xy", "T0 sigma^-2", {0, 0, 0, 0, 0, 0}, {}});
  zerog::write_field_file(folder / "fields.h5", set);
  std::ifstream xmf(folder / "fields.xmf");
  const std::string text((std::istreambuf_iterator<char>(xmf)), {});
  EXPECT_NE(text.find("<Attribute Name=\"u\" AttributeType=\"Vector\""), std::string::npos) << text;
  EXPECT_NE(text.find("<Attribute Name=\"mode0_u_re\" AttributeType=\"Vector\""), std::string::npos) << text;
  EXPECT_NE(text.find("Dimensions=\"2 3 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">fields.h5:/vectors/u<"),
            std::string::npos) << text;
  int vectors = 0;
  for (auto at = text.find("AttributeType=\"Vector\""); at != std::string::npos; at = text.find("AttributeType=\"Vector\"", at + 1))
    ++vectors;
  EXPECT_EQ(vectors, 2) << text;
  const hid_t file = H5Fopen((folder / "fields.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  std::vector<double> u(18);
  const hid_t set_id = H5Dopen2(file, "/vectors/u", H5P_DEFAULT);
  ASSERT_GE(set_id, 0);
  H5Dread(set_id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, u.data());
  H5Dclose(set_id);
  EXPECT_EQ(H5Lexists(file, "/vectors/P_x", H5P_DEFAULT), 0);
  H5Fclose(file);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(u[3 * k], k + 1);
    EXPECT_EQ(u[3 * k + 1], -(k + 1));
    EXPECT_EQ(u[3 * k + 2], 0.0);
  }
  EXPECT_EQ(zerog::read_field_file(folder / "fields.h5").fields.size(), set.fields.size());  // the reader skips them
}

TEST(FieldFile, FixedLengthStringsOfOtherWritersAreRead) {
  // zerog writes variable-length strings; a file whose unit and parameters are fixed-length
  // strings (as h5py's numpy.bytes_ or other tools write them) reads the same.
  const auto folder = fresh_folder("fixed_strings");
  const auto written = example();
  zerog::write_field_file(folder / "fields.h5", written);
  const hid_t file = H5Fopen((folder / "fields.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const auto replace = [](hid_t target, const char* name, const std::string& text) {
    H5Adelete(target, name);
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, text.size());
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attribute = H5Acreate2(target, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(H5Awrite(attribute, type, text.data()), 0);
    H5Aclose(attribute), H5Sclose(space), H5Tclose(type);
  };
  replace(file, "parameters", written.parameters.dump());
  const hid_t T = H5Dopen2(file, "/fields/T", H5P_DEFAULT);
  replace(T, "unit", "T0");
  H5Dclose(T);
  H5Fclose(file);
  const auto read = zerog::read_field_file(folder / "fields.h5");
  EXPECT_EQ(read.parameters, written.parameters);
  EXPECT_EQ(read.find("T")->unit, "T0");
}

TEST(FieldFile, GridCoordinatesInBothUnits) {
  const auto g = example().grid;
  EXPECT_EQ(g.centres(0), (std::vector<double>{5, 15, 25}));
  EXPECT_EQ(g.edges(1, 5.0), (std::vector<double>{0, 2, 4}));
}

TEST(FieldFile, FailedWriteLeavesNoFile) {
  const auto folder = fresh_folder("failed");
  auto bad = example();
  bad.fields[1].value.pop_back();
  EXPECT_THROW(zerog::write_field_file(folder / "fields.h5", bad), zerog::InputError);
  EXPECT_TRUE(fs::is_empty(folder));
}

TEST(FieldFile, ADamagedDatasetSizeIsRefusedBeforeAnythingIsAllocated) {
  // A field of 2^40 values (chunked, never written: the file stays small) where the grid
  // has 6: refused from the stated size, not after allocating 8 TB.
  const auto folder = fresh_folder("huge");
  zerog::write_field_file(folder / "fields.h5", example());
  const hid_t file = H5Fopen((folder / "fields.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  ASSERT_GE(H5Ldelete(file, "/fields/n", H5P_DEFAULT), 0);
  const hsize_t size = hsize_t{1} << 40, chunk = 1024;
  const hid_t space = H5Screate_simple(1, &size, nullptr);
  const hid_t layout = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(layout, 1, &chunk);
  const hid_t set = H5Dcreate2(file, "/fields/n", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, layout, H5P_DEFAULT);
  ASSERT_GE(set, 0);
  H5Dclose(set), H5Pclose(layout), H5Sclose(space), H5Fclose(file);
  try {
    zerog::read_field_file(folder / "fields.h5");
    ADD_FAILURE() << "a field of 2^40 values on a 3 x 2 grid was read";
  } catch (const zerog::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'n' has 1099511627776 values where 6 are expected"), std::string::npos)
        << e.what();
  }
}

TEST(AtomicWrite, InterruptedWriteLeavesOldContentAndNoPartialFile) {
  const auto folder = fresh_folder("atomic");
  zerog::write_text_atomically(folder / "summary.json", "old\n");
  EXPECT_THROW(zerog::write_atomically(folder / "summary.json",
                                       [](const fs::path& temporary) {
                                         std::ofstream(temporary) << "half of the new";
                                         throw zerog::RuntimeFailure("interrupted");
                                       }),
               zerog::RuntimeFailure);
  std::ifstream in(folder / "summary.json");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(text, "old\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(folder), fs::directory_iterator{}), 1);
}

TEST(OutputFolder, FinishedRunIsNotOverwrittenSilently) {
  const auto folder = fresh_folder("finished");
  zerog::write_json_atomically(folder / "summary.json", {{"done", true}});
  EXPECT_THROW(zerog::prepare_output_folder(folder, false), zerog::InputError);
  EXPECT_NO_THROW(zerog::prepare_output_folder(folder, true));
}

}  // namespace
