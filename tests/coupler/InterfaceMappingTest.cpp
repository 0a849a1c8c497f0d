#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <random>

#include "common/Error.hpp"
#include "coupler/InterfaceMapping.hpp"

namespace pfsi::coupler {
namespace {

protocol::InterfaceMesh mesh(const std::vector<std::int64_t>& ids, const std::vector<double>& xy) {
  protocol::InterfaceMesh m;
  m.nodeIds = ids;
  m.coordinates = xy;
  for (std::size_t i = 0; i + 1 < ids.size(); ++i) {
    m.segments.push_back(static_cast<std::int64_t>(i));
    m.segments.push_back(static_cast<std::int64_t>(i + 1));
  }
  return m;
}

std::string fieldOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.field();
  }
  return "(no error)";
}

TEST(InterfaceMapping, MatchingPairsNodesByIdInAnyOrder) {
  const auto structure = mesh({1, 2, 3}, {0, 0, 1, 0, 2, 0});
  const auto fluid = mesh({3, 1, 2}, {2, 0, 0, 0, 1, 1e-10});
  const InterfaceMapping m = matchingMapping(fluid, structure, 1e-8);
  const std::vector<double> d = {0.1, 0.2, 1.1, 1.2, 2.1, 2.2};
  EXPECT_EQ(m.toFluid(d), (std::vector<double>{2.1, 2.2, 0.1, 0.2, 1.1, 1.2}));
  EXPECT_EQ(m.toStructure(m.toFluid(d)), d);
}

TEST(InterfaceMapping, MatchingRejectsDifferentNodeCounts) {
  const auto structure = mesh({1, 2, 3}, {0, 0, 1, 0, 2, 0});
  const auto fluid = mesh({1, 2}, {0, 0, 1, 0});
  EXPECT_EQ(fieldOf([&] { matchingMapping(fluid, structure, 1e-8); }), "coupling.mapping");
}

TEST(InterfaceMapping, MatchingRejectsUnknownIdsAndDistantNodes) {
  const auto structure = mesh({1, 2}, {0, 0, 1, 0});
  EXPECT_EQ(fieldOf([&] { matchingMapping(mesh({1, 7}, {0, 0, 1, 0}), structure, 1e-8); }), "coupling.mapping");
  EXPECT_EQ(fieldOf([&] { matchingMapping(mesh({1, 2}, {0, 0, 1, 1e-6}), structure, 1e-8); }), "coupling.mapping");
}

TEST(InterfaceMapping, ValidationNamesTheMesh) {
  protocol::InterfaceMesh bad = mesh({1, 2}, {0, 0, 1});
  EXPECT_EQ(fieldOf([&] { validateInterfaceMesh(bad, "fluid interface mesh"); }), "fluid interface mesh");
  bad = mesh({1, 2}, {0, 0, 1, 0});
  bad.segments = {0, 2};
  EXPECT_EQ(fieldOf([&] { validateInterfaceMesh(bad, "structure interface mesh"); }), "structure interface mesh");
}

TEST(InterfaceMapping, NonMatchingNeedsStructureSegments) {
  auto structure = mesh({1, 2}, {0, 0, 1, 0});
  structure.segments.clear();
  EXPECT_EQ(fieldOf([&] { nonMatchingMapping(mesh({1}, {0.5, 0}), structure); }), "coupling.mapping");
}

/// A random polyline of `n` nodes, a gently curved wavy line; and `m` random points lying on it.
struct RandomPolylines {
  protocol::InterfaceMesh structure, fluid;
};
RandomPolylines randomPolylines(unsigned seed, std::size_t n, std::size_t m) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> xs(n);
  for (auto& x : xs) x = u(rng);
  std::sort(xs.begin(), xs.end());
  std::vector<std::int64_t> ids(n);
  std::iota(ids.begin(), ids.end(), 0);
  std::vector<double> sxy;
  for (double x : xs) {
    sxy.push_back(x);
    sxy.push_back(0.1 * std::sin(3.0 * x) + 0.02 * u(rng));
  }
  RandomPolylines p;
  p.structure = mesh(ids, sxy);
  std::vector<double> fxy;
  std::vector<std::int64_t> fids;
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t s = static_cast<std::size_t>(u(rng) * static_cast<double>(n - 1));
    const double xi = u(rng);
    fxy.push_back((1 - xi) * sxy[2 * s] + xi * sxy[2 * s + 2]);
    fxy.push_back((1 - xi) * sxy[2 * s + 1] + xi * sxy[2 * s + 3]);
    fids.push_back(static_cast<std::int64_t>(1000 + i));
  }
  p.fluid = mesh(fids, fxy);
  return p;
}

TEST(InterfaceMapping, NonMatchingInterpolatesLinearFieldsExactlyOnThePolyline) {
  const RandomPolylines p = randomPolylines(7, 13, 40);
  const InterfaceMapping m = nonMatchingMapping(p.fluid, p.structure);
  // A linear field u(x, y) = (1 + 2x − y, 3 − x + 4y) is linear along every segment, hence interpolated exactly.
  std::vector<double> d;
  for (std::size_t j = 0; j < p.structure.nodeCount(); ++j) {
    const double x = p.structure.coordinates[2 * j], y = p.structure.coordinates[2 * j + 1];
    d.push_back(1 + 2 * x - y);
    d.push_back(3 - x + 4 * y);
  }
  const std::vector<double> df = m.toFluid(d);
  for (std::size_t i = 0; i < p.fluid.nodeCount(); ++i) {
    const double x = p.fluid.coordinates[2 * i], y = p.fluid.coordinates[2 * i + 1];
    EXPECT_NEAR(df[2 * i], 1 + 2 * x - y, 1e-12);
    EXPECT_NEAR(df[2 * i + 1], 3 - x + 4 * y, 1e-12);
  }
}

TEST(InterfaceMapping, NonMatchingPreservesTotalForceAndVirtualWork) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const RandomPolylines p = randomPolylines(seed, 5 + 3 * seed, 17 + 5 * seed);
    // Fluid nodes off the structure line too: the mapping projects them.
    protocol::InterfaceMesh fluid = p.fluid;
    std::mt19937 rng(seed + 100);
    std::normal_distribution<double> noise(0.0, 0.01);
    for (double& c : fluid.coordinates) c += noise(rng);
    const InterfaceMapping m = nonMatchingMapping(fluid, p.structure);
    std::vector<double> ff(2 * fluid.nodeCount()), ds(2 * p.structure.nodeCount());
    for (double& f : ff) f = noise(rng) * 1e4;
    for (double& d : ds) d = noise(rng);
    const std::vector<double> fs = m.toStructure(ff), df = m.toFluid(ds);
    double forceF[2] = {0, 0}, forceS[2] = {0, 0}, workF = 0, workS = 0, scale = 0;
    for (std::size_t i = 0; i < ff.size(); ++i) {
      forceF[i % 2] += ff[i];
      workF += ff[i] * df[i];
      scale += std::abs(ff[i] * df[i]);
    }
    for (std::size_t j = 0; j < fs.size(); ++j) {
      forceS[j % 2] += fs[j];
      workS += fs[j] * ds[j];
    }
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(forceS[k], forceF[k], 1e-12 * 1e4 * static_cast<double>(ff.size()));
    EXPECT_NEAR(workS, workF, 1e-14 * scale);
  }
}

TEST(InterfaceMapping, NonMatchingClampsANodeBeyondTheEnd) {
  const auto structure = mesh({1, 2, 3}, {0, 0, 1, 0, 2, 0});
  const auto fluid = mesh({10, 11}, {2.5, 0.1, -0.3, -0.2});
  const InterfaceMapping m = nonMatchingMapping(fluid, structure);
  const std::vector<double> d = {0.1, 0.2, 1.1, 1.2, 2.1, 2.2};
  EXPECT_EQ(m.toFluid(d), (std::vector<double>{2.1, 2.2, 0.1, 0.2}));
  const std::vector<double> fs = m.toStructure({5, 6, 7, 8});
  EXPECT_EQ(fs, (std::vector<double>{7, 8, 0, 0, 5, 6}));
}

TEST(InterfaceMapping, MortarPreservesTotalForceVirtualWorkAndRigidMotions) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const RandomPolylines p = randomPolylines(seed, 5 + 3 * seed, 17 + 5 * seed);
    protocol::InterfaceMesh fluid = p.fluid;
    std::mt19937 rng(seed + 200);
    std::normal_distribution<double> noise(0.0, 0.01);
    for (double& c : fluid.coordinates) c += noise(rng);
    const InterfaceMapping m = mortarMapping(fluid, p.structure);
    std::vector<double> ff(2 * fluid.nodeCount()), ds(2 * p.structure.nodeCount());
    for (double& f : ff) f = noise(rng) * 1e4;
    for (double& d : ds) d = noise(rng);
    const std::vector<double> fs = m.toStructure(ff), df = m.toFluid(ds);
    double forceF[2] = {0, 0}, forceS[2] = {0, 0}, workF = 0, workS = 0, scale = 0;
    for (std::size_t i = 0; i < ff.size(); ++i) {
      forceF[i % 2] += ff[i];
      workF += ff[i] * df[i];
      scale += std::abs(ff[i] * df[i]);
    }
    for (std::size_t j = 0; j < fs.size(); ++j) {
      forceS[j % 2] += fs[j];
      workS += fs[j] * ds[j];
    }
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(forceS[k], forceF[k], 1e-12 * 1e4 * static_cast<double>(ff.size()));
    EXPECT_NEAR(workS, workF, 1e-14 * scale);
    // A rigid translation reaches every fluid node unchanged (rows of W sum to 1).
    std::vector<double> translation;
    for (std::size_t j = 0; j < p.structure.nodeCount(); ++j) translation.insert(translation.end(), {0.3, -0.7});
    const std::vector<double> moved = m.toFluid(translation);
    for (std::size_t i = 0; i < fluid.nodeCount(); ++i) {
      EXPECT_NEAR(moved[2 * i], 0.3, 1e-14);
      EXPECT_NEAR(moved[2 * i + 1], -0.7, 1e-14);
    }
  }
}

TEST(InterfaceMapping, MortarTurnsAUniformPressureIntoTheStructuresConsistentNodalForces) {
  // The bird-on-panel layout: a coarse fluid wall (35 nodes) on a fine structure edge (201 nodes), same extent.
  // Fluid nodal forces of a uniform traction p (f_i = p L_i, L_i the node's share of the wall) must reach the
  // structure as p L_j (its own shares): exact here (collinear lines, break points at the structure nodes).
  const double span = 0.4064, p = -1e6;
  std::vector<std::int64_t> fids, sids;
  std::vector<double> fxy, sxy;
  for (int i = 0; i < 35; ++i) {
    fids.push_back(i);
    fxy.insert(fxy.end(), {-0.5 * span + span * i / 34.0, 0.0});
  }
  for (int j = 0; j < 201; ++j) {
    sids.push_back(1000 + j);
    sxy.insert(sxy.end(), {-0.5 * span + span * j / 200.0, 0.0});
  }
  const auto fluid = mesh(fids, fxy), structure = mesh(sids, sxy);
  std::vector<double> ff;
  for (int i = 0; i < 35; ++i) ff.insert(ff.end(), {0.0, p * span / 34.0 * ((i == 0 || i == 34) ? 0.5 : 1.0)});
  const std::vector<double> fs = mortarMapping(fluid, structure).toStructure(ff);
  for (int j = 0; j < 201; ++j) {
    const double expected = p * span / 200.0 * ((j == 0 || j == 200) ? 0.5 : 1.0);
    EXPECT_NEAR(fs[2 * j + 1], expected, 1e-12 * std::abs(expected)) << "structure node " << j;
    EXPECT_EQ(fs[2 * j], 0.0);
  }
  // The point-projection mapping puts each fluid force on the one or two nearest structure nodes instead:
  // most structure nodes get nothing, the others several times their share.
  const std::vector<double> point = nonMatchingMapping(fluid, structure).toStructure(ff);
  int unloaded = 0;
  for (int j = 1; j < 200; ++j) unloaded += point[2 * j + 1] == 0.0;
  EXPECT_GT(unloaded, 100);
}

TEST(InterfaceMapping, MortarNeedsStructureSegments) {
  protocol::InterfaceMesh structure = mesh({1, 2}, {0, 0, 1, 0});
  structure.segments.clear();
  EXPECT_EQ(fieldOf([&] { mortarMapping(mesh({1}, {0.5, 0}), structure); }), "coupling.mapping");
}

}  // namespace
}  // namespace pfsi::coupler
