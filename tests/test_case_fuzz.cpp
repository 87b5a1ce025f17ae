// A fuzzer of the case loader: random mutations of the shipped cases (numbers scaled by
// large factors, signs flipped, NaN and inf, lines deleted and duplicated, keys and values
// swapped, garbage bytes, very long strings, deep nesting, random --set overrides), each
// loaded and checked in-process as `zerog check` does (parse_case, then check_case). Every
// outcome must be a valid case with finite derived values or an InputError (exit 2); any
// other exception, or a case slower than a second, is a failure. Fixed seeds.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "zerog/core/case.hpp"
#include "zerog/core/errors.hpp"

namespace {
namespace fs = std::filesystem;
using namespace zerog;

std::vector<std::string> shipped_cases() {
  std::vector<fs::path> paths;
  for (const auto& entry : fs::directory_iterator(CASES_DIR))
    if (entry.path().extension() == ".toml") paths.push_back(entry.path());
  std::sort(paths.begin(), paths.end());  // the same order, hence the same mutations, everywhere
  std::vector<std::string> texts;
  for (const auto& p : paths) {
    std::ifstream in(p, std::ios::binary);
    texts.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return texts;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const auto end = text.find('\n', begin);
    lines.push_back(text.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  return lines;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  return text;
}

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : random_(seed) {}

  std::size_t below(std::size_t n) { return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(random_); }
  bool coin() { return below(2) == 0; }

  /// A number or number-like token that stresses the loader's ranges and arithmetic.
  std::string wild_number(const std::string& original) {
    static const std::vector<std::string> specials = {
        "nan", "+nan", "-nan", "inf", "-inf", "+inf", "0", "-0", "0.0", "1e308", "-1e308", "1e-308", "5e-324",
        "1e300", "1e-300", "9223372036854775807", "-9223372036854775808", "9223372036854775808", "1", "2", "3",
        "4e8", "1e12", "1e-12", "0.9069", "0.785398", "65536", "65537", "2147483648", "\"inf\"", "\"nan\"", "1_000",
        "0x7fffffffffffffff", "0b1", "0o7", "1e", "--1", "1..2", "true", "[]", "{}"};
    if (coin()) return specials[below(specials.size())];
    double v = 1.0;
    try {
      v = std::stod(original);
    } catch (...) {
    }
    const double factor = std::pow(10.0, static_cast<double>(below(601)) - 300.0);
    const double result = (coin() ? -1 : 1) * v * factor;
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, coin() ? "%.17g" : "%g", result);
    return buffer;
  }

  std::string garbage(std::size_t length) {
    std::string s;
    for (std::size_t k = 0; k < length; ++k) s += static_cast<char>(below(256));
    return s;
  }

  std::string mutate(const std::string& text) {
    auto lines = lines_of(text);
    const int rounds = 1 + static_cast<int>(below(2));
    for (int r = 0; r < rounds; ++r) {
      const std::size_t at = below(lines.size());
      std::string& line = lines[at];
      switch (below(12)) {
        case 0:
        case 1: {  // a number replaced by a wild one
          const auto eq = line.find('=');
          if (eq != std::string::npos) line = line.substr(0, eq + 1) + " " + wild_number(line.substr(eq + 1));
          break;
        }
        case 2: lines.erase(lines.begin() + static_cast<long>(at)); break;
        case 3: lines.insert(lines.begin() + static_cast<long>(at), line); break;  // a duplicated line
        case 4: {  // key and value swapped
          const auto eq = line.find('=');
          if (eq != std::string::npos) line = line.substr(eq + 1) + " = " + line.substr(0, eq);
          break;
        }
        case 5: line.insert(below(line.size() + 1), garbage(1 + below(8))); break;
        case 6: {  // a very long string value or key
          const std::string long_text(1000 + below(200000), coin() ? 'x' : '9');
          const auto eq = line.find('=');
          line = eq != std::string::npos && coin() ? line.substr(0, eq + 1) + " \"" + long_text + "\"" : long_text + " = 1";
          break;
        }
        case 7: {  // deep nesting of arrays or inline tables
          const std::size_t depth = 1 + below(2000);
          const bool arrays = coin();
          std::string nested = arrays ? std::string(depth, '[') + "1" + std::string(depth, ']') : "";
          if (!arrays) {
            for (std::size_t k = 0; k < depth; ++k) nested += "{a = ";
            nested += "1" + std::string(depth, '}');
          }
          const auto eq = line.find('=');
          line = (eq != std::string::npos ? line.substr(0, eq + 1) : std::string("grid =")) + " " + nested;
          break;
        }
        case 8: {  // a known key with a wild value, maybe in another section
          static const std::vector<std::string> keys = {
              "L_over_lambda", "L_sigma", "packing_fraction", "N", "alpha", "alpha_w", "T_wall", "T_bottom",
              "T_top", "gravity", "seed", "warmup", "sample", "warmup_time", "sample_time", "checkpoint_interval",
              "tc_time", "cell_size", "sample_interval", "x", "y", "grid", "sonine", "model", "walls", "storage"};
          lines.insert(lines.begin() + static_cast<long>(at), keys[below(keys.size())] + " = " + wild_number("1"));
          break;
        }
        case 9: {  // a section header moved, dropped or doubled
          static const std::vector<std::string> sections = {"[physics]", "[walls]", "[particles]", "[continuum]",
                                                            "[physics.x]", "[[physics]]", "[set]", "[]"};
          lines.insert(lines.begin() + static_cast<long>(at), sections[below(sections.size())]);
          break;
        }
        case 10: {  // wall kinds and models that exist, or not
          static const std::vector<std::string> choices = {
              "x = \"periodic\"", "y = \"periodic\"", "y = \"elastic\"", "x = \"thermal\"", "y = \"inelastic\"",
              "model = \"grad13\"", "model = \"r13\"", "walls = \"kinetic\"", "walls = \"fixed\"",
              "grid = [65536, 65536]", "grid = [2000, 2000]", "grid = [4, 4]", "grid = [1, 1]", "N = 1",
              "sample_interval = 1e-300", "storage = \"lists\""};
          lines.insert(lines.begin() + static_cast<long>(at), choices[below(choices.size())]);
          break;
        }
        default: line.erase(below(line.size() + 1), below(8)); break;  // a cut
      }
      if (lines.empty()) lines.push_back("");
    }
    return joined(lines);
  }

  std::vector<Override> overrides() {
    static const std::vector<std::string> keys = {
        "physics.alpha", "physics.N", "physics.L_over_lambda", "physics.L_sigma", "physics.packing_fraction",
        "physics.T_wall", "physics.T_bottom", "physics.gravity", "walls.x", "walls.y", "particles.grid",
        "particles.sample", "particles.sample_time", "particles.sample_interval", "continuum.grid", "continuum.model",
        "continuum.walls", "physics", "physics..alpha", "nosuch.key", "physics.alpha.x"};
    std::vector<Override> set;
    const std::size_t count = below(3);
    for (std::size_t k = 0; k < count; ++k)
      set.push_back({keys[below(keys.size())], coin() ? wild_number("1") : garbage(below(6))});
    return set;
  }

 private:
  std::mt19937_64 random_;
};

struct Counts {
  int tried = 0, valid = 0, refused = 0, other = 0;
};

/// Loads and checks one mutated case as `zerog check` does; any failure is recorded.
void try_case(const std::string& text, const std::vector<Override>& set, Counts& counts) {
  ++counts.tried;
  const auto start = std::chrono::steady_clock::now();
  std::string failure;
  try {
    const Case c = parse_case(text, "fuzz.toml", set);
    check_case(c, ResourceLimits{16e9});
    const auto& d = c.derived;
    for (double v : {d.L_sigma, d.number_density, d.packing_fraction, d.lambda_sigma, d.L_over_lambda, d.knudsen,
                     estimated_snapshots(c), sample_interval(c), collision_frequency(c)})
      if (!std::isfinite(v) || v < 0) failure = "a derived value is not finite: " + derived_json(c).dump();
    if (d.N < 1 || !(d.L_sigma > 1) || !(d.packing_fraction < kMaxPackingFraction))
      failure = "derived values out of range: " + derived_json(c).dump();
    if (failure.empty()) ++counts.valid;
  } catch (const InputError&) {
    ++counts.refused;
  } catch (const std::exception& e) {
    failure = std::string("not an InputError: ") + e.what();
  } catch (...) {
    failure = "a non-standard exception";
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (failure.empty() && seconds > 1.0) failure = "took " + std::to_string(seconds) + " s";
  if (!failure.empty()) {
    ++counts.other;
    std::string shown = text.substr(0, 400);
    ADD_FAILURE() << failure << "\ncase (first 400 bytes):\n" << shown;
  }
}

void fuzz(int count, std::uint64_t seed) {
  const auto cases = shipped_cases();
  ASSERT_FALSE(cases.empty());
  Mutator mutator(seed);
  Counts counts;
  for (const auto& text : cases) try_case(text, {}, counts);  // the unmutated ones first
  while (counts.tried < count) {
    const std::string& base = cases[mutator.below(cases.size())];
    const bool with_overrides = mutator.below(4) == 0;
    try_case(mutator.mutate(base), with_overrides ? mutator.overrides() : std::vector<Override>{}, counts);
  }
  std::printf("case fuzzer (seed %llu): tried %d, valid %d, exit 2 %d, other %d\n",
              static_cast<unsigned long long>(seed), counts.tried, counts.valid, counts.refused, counts.other);
  EXPECT_EQ(counts.other, 0);
  EXPECT_GT(counts.valid, 0);
  EXPECT_GT(counts.refused, 0);
}

TEST(CaseFuzz, MutatedShippedCases) { fuzz(400, 24); }

// Under the CTest label `long` (tests/CMakeLists.txt); disabled when the binary runs alone.
TEST(CaseFuzz, DISABLED_ManyMutatedShippedCases) { fuzz(50000, 2024); }

}  // namespace
