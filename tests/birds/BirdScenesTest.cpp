// Bird-strike scenes on rigid targets (cases/bird_shapes.md): every projectile shape of the same mass gives the
// plate its own momentum (I = m v), and an oblique bird gives the plate its normal momentum (I_n = m v sin θ).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "common/Json.hpp"
#include "fluid_pfem/FluidScene.hpp"
#include "fluid_pfem/StandaloneRun.hpp"

using namespace pfsi;
using namespace pfsi::fluid;

namespace {

constexpr double kPi = 3.14159265358979323846;
// m v of the exact pseudo-bird R = 0.06 m, ρ = 1000, v = 100 m/s: R² (π/2 + 4) ρ v; every shape has this area.
const double kMomentum = 0.06 * 0.06 * (kPi / 2 + 4) * 1000 * 100;

struct RunOutput {
  int exitCode = -1;
  Json summary;
  std::map<std::string, std::vector<double>> history;  ///< column -> values per accepted step
};

RunOutput runCase(const std::string& name) {
  const Json scene = readJsonFile(std::string(PFSI_SOURCE_DIR) + "/cases/" + name + ".json");
  const std::string dir = (std::filesystem::temp_directory_path() / ("pfsi_birds_" + name)).string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Json quiet = scene;
  quiet["time"]["output_interval"] = 0.0;  // no particle snapshots: the test reads the history and summary
  RunOutput out;
  out.exitCode = runStandalone(readFluidScene(quiet), dir);
  out.summary = readJsonFile(dir + "/summary_fluid.json");
  std::ifstream csv(dir + "/history_fluid.csv");
  std::string line, cell;
  std::getline(csv, line);
  std::vector<std::string> columns;
  for (std::stringstream header(line); std::getline(header, cell, ',');) columns.push_back(cell);
  while (std::getline(csv, line)) {
    std::stringstream row(line);
    for (std::size_t c = 0; c < columns.size() && std::getline(row, cell, ','); ++c)
      out.history[columns[c]].push_back(std::stod(cell));
  }
  return out;
}

/// Σ column·dt over the accepted steps (the history's time is the end of each step).
double integral(const RunOutput& run, const std::string& column) {
  const std::vector<double>& t = run.history.at("time");
  const std::vector<double>& f = run.history.at(column);
  double sum = 0, previous = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    sum += f[i] * (t[i] - previous);
    previous = t[i];
  }
  return sum;
}

void expectFinite(const RunOutput& run) {
  for (const auto& [column, values] : run.history)
    for (double x : values) ASSERT_TRUE(std::isfinite(x)) << column;
}

}  // namespace

class BirdShape : public ::testing::TestWithParam<const char*> {};

TEST_P(BirdShape, ImpulseEqualsItsMomentum) {
  const RunOutput run = runCase(std::string("bird_shape_") + GetParam());
  ASSERT_EQ(run.exitCode, 0);
  expectFinite(run);
  const Json& m = run.summary["metrics"];
  const double momentum = m["fluid_momentum_initial"].get<double>();
  EXPECT_NEAR(momentum, kMomentum, 0.05 * kMomentum);  // the meshed shape has the exact area within the lattice
  EXPECT_NEAR(m["wall_impulse"].get<double>(), momentum, 0.03 * momentum);
  RecordProperty("impulse_over_momentum", std::to_string(m["wall_impulse"].get<double>() / momentum));
  // Momentum balance I + P_final·n − P_initial·n (n = (0, −1)): not asserted, the fluid creates mass while it
  // spreads (docs/fluid.md "Mass") and the created particles carry momentum; measured in docs/bird-scenes.md.
  RecordProperty("momentum_balance",
                 std::to_string(m["wall_impulse"].get<double>() - run.history.at("momentum_y").back() - momentum));
}

INSTANTIATE_TEST_SUITE_P(SameMass, BirdShape, ::testing::Values("pseudo_bird", "stadium", "cylinder", "ellipse"));

void checkOblique(int degrees) {
  const RunOutput run = runCase("bird_oblique_" + std::to_string(degrees));
  ASSERT_EQ(run.exitCode, 0);
  expectFinite(run);
  const Json& m = run.summary["metrics"];
  const double normal = kMomentum * std::sin(degrees * kPi / 180);  // m v sin θ of the exact shape
  const double meshed = m["fluid_momentum_initial"].get<double>();  // P·n of the meshed bird
  EXPECT_NEAR(meshed, normal, 0.05 * normal);
  EXPECT_NEAR(m["wall_impulse"].get<double>(), meshed, 0.05 * meshed);
  ::testing::Test::RecordProperty("normal_impulse_over_momentum",
                                  std::to_string(m["wall_impulse"].get<double>() / meshed));
  ::testing::Test::RecordProperty("tangential_impulse", std::to_string(integral(run, "plate_force_x")));
}

class BirdOblique : public ::testing::TestWithParam<int> {};

TEST_P(BirdOblique, NormalImpulseIsTheNormalMomentum) { checkOblique(GetParam()); }

// 30° was a known failure until 2026-12-17 (normal impulse 1.053 x the meshed m v sin θ: the +40 % mass the
// sliding sheet gained carried normal momentum to the plate). With the pseudo-bird's contact by gap
// (docs/fluid-remeshing.md) measured 0.981 / 0.985 / 0.970 at 30° / 45° / 60°, momentum balance within 0.5 %
// (mass still +20 % at 30°, +9 to +10 % at 45° and 60°). With the momentum-neutral area correction (2026-12-17
// evening): 0.979 / 0.976 / 0.972, mass 0.00 % at the end (with uniform weights 45° fell to 0.926); with the
// contact-triangle split as well (the committed scenes) 0.965 / 0.973 / 0.971, largest drift 0.38-0.49 %.
INSTANTIATE_TEST_SUITE_P(Angles, BirdOblique, ::testing::Values(30, 45, 60));
