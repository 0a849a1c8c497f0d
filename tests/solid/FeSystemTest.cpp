// The assembled finite-element system: global tangent against finite differences, patch test on a distorted
// mesh through the full Newton solve, mass conservation of the assembled mass matrix.
#include <gtest/gtest.h>

#include "solid_fem/FeSystem.hpp"
#include "solid_fem/Materials.hpp"
#include "solid_fem/MeshGenerator.hpp"
#include "solid_fem/SolidSimulation.hpp"
#include "solid_fem/TimeIntegrator.hpp"

using namespace pfsi;
using namespace pfsi::solid;

namespace {
std::shared_ptr<const Material> material(const std::string& type) {
  Json j = {{"type", type}, {"E", 200.0}, {"nu", 0.3}, {"density", 7.0}};
  if (type == "j2_plastic") {
    j["yield_stress"] = 0.5;
    j["hardening"] = {{"type", "linear"}, {"modulus", 20.0}};
  }
  return makeMaterial(JsonView(j, "material"));
}

Mesh distortedMesh() {
  BlockSpec b;
  b.corners = {Eigen::Vector2d(0, 0), Eigen::Vector2d(2, 0.2), Eigen::Vector2d(2.3, 1.4), Eigen::Vector2d(-0.2, 1.0)};
  b.nx = 3;
  b.ny = 3;
  Mesh m = generateBlock(b);
  m.nodes[5] += Eigen::Vector2d(0.07, -0.05);  // interior nodes moved off the bilinear map
  m.nodes[10] += Eigen::Vector2d(-0.06, 0.04);
  m.validate("mesh");
  return m;
}
/// The distorted mesh with every quadrilateral split into two triangles (as a Gmsh triangle mesh would come).
Mesh triangulated(const Mesh& quads) {
  Mesh m = quads;
  m.cells.clear();
  for (const Cell& c : quads.cells) {
    m.cells.push_back({CellShape::Tri3, {{c.nodes[0], c.nodes[1], c.nodes[2], -1}}});
    m.cells.push_back({CellShape::Tri3, {{c.nodes[0], c.nodes[2], c.nodes[3], -1}}});
  }
  m.validate("mesh");
  return m;
}
}  // namespace

TEST(FeSystem, AssembledTangentMatchesCentralDifferences) {
  for (const std::string type : {"neo_hookean", "j2_plastic"}) {
    for (const Mesh& mesh : {distortedMesh(), triangulated(distortedMesh())}) {
      FeSystem system(mesh, material(type), FeSettings{});
      Eigen::VectorXd u(mesh.dofCount());
      for (int a = 0; a < mesh.nodeCount(); ++a)  // stretch + shear large enough to yield
        u.segment<2>(2 * a) =
            Eigen::Vector2d(0.02 * mesh.nodes[a].x() + 0.01 * mesh.nodes[a].y(), -0.008 * mesh.nodes[a].y());
      Eigen::VectorXd f;
      Eigen::SparseMatrix<double> k;
      ASSERT_EQ(system.evaluate(u, f, &k), SolveStatus::Converged);
      const Eigen::MatrixXd dense(k);
      const double h = 1e-7;
      double worst = 0.0;
      for (int j = 0; j < mesh.dofCount(); ++j) {
        Eigen::VectorXd up = u, um = u, fp, fm;
        up[j] += h;
        um[j] -= h;
        ASSERT_EQ(system.evaluate(up, fp, nullptr), SolveStatus::Converged);
        ASSERT_EQ(system.evaluate(um, fm, nullptr), SolveStatus::Converged);
        worst = std::max(worst, ((fp - fm) / (2 * h) - dense.col(j)).cwiseAbs().maxCoeff());
      }
      EXPECT_LT(worst, 1e-6 * dense.cwiseAbs().maxCoeff()) << type << ", " << mesh.cells.size() << " cells";
    }
  }
}

TEST(FeSystem, PatchTestIsExactThroughTheNewtonSolve) {
  // Linear elastic, boundary nodes driven by u = A X + c: interior nodes must follow to round-off, on
  // quadrilaterals (standard and F-bar) and on triangles.
  for (const Mesh& mesh : {distortedMesh(), triangulated(distortedMesh())}) {
    Eigen::Matrix2d A;
    A << 1e-3, 4e-4, -2e-4, 6e-4;
    const Eigen::Vector2d c(1e-4, -3e-4);
    BoundaryConditions bcs(mesh.dofCount());
    std::vector<int> boundary;
    for (const Segment& s : mesh.boundarySegments()) boundary.insert(boundary.end(), s.begin(), s.end());
    for (int a : boundary) {
      const Eigen::Vector2d ua = A * mesh.nodes[a] + c;
      bcs.addConstraint(2 * a, ua.x());
      bcs.addConstraint(2 * a + 1, ua.y());
    }
    for (const VolumetricTreatment vt : {VolumetricTreatment::Standard, VolumetricTreatment::FBar}) {
      FeSystem system(mesh, material("linear_elastic"), FeSettings{vt, false});
      IntegratorSettings settings;
      settings.quasiStatic = true;
      TimeIntegrator ti(system, bcs, mesh, settings);
      ASSERT_EQ(ti.initialize(0.0, Eigen::VectorXd::Zero(mesh.dofCount()), Eigen::VectorXd()), SolveStatus::Converged);
      ASSERT_EQ(ti.step(1.0).status, SolveStatus::Converged);
      ti.accept();
      for (int a = 0; a < mesh.nodeCount(); ++a)
        EXPECT_LT((ti.state().u.segment<2>(2 * a) - (A * mesh.nodes[a] + c)).norm(), 1e-15) << "node " << a;
    }
  }
}

TEST(FeSystem, MassMatrixCarriesTheTotalMassInEachDirection) {
  const Mesh mesh = distortedMesh();
  double area = 0.0;
  for (int c = 0; c < static_cast<int>(mesh.cells.size()); ++c) area += mesh.cellArea(c);
  for (bool lumped : {false, true}) {
    FeSystem system(mesh, material("linear_elastic"), FeSettings{VolumetricTreatment::FBar, lumped});
    Eigen::VectorXd ex = Eigen::VectorXd::Zero(mesh.dofCount());
    for (int a = 0; a < mesh.nodeCount(); ++a) ex[2 * a] = 1.0;
    EXPECT_NEAR(ex.dot(system.massMatrix() * ex), 7.0 * area, 1e-12) << "lumped " << lumped;
  }
}

TEST(PlasticZone, MeasuresTheSpanwiseUnionAndTheAreaOfTheCellsAboveTheThreshold) {
  // A 10 x 2 panel of 0.1 x 0.05 cells, cells numbered row by row from the bottom left. Plastic: bottom cells
  // 2, 3 and 7, top cells 3 and 4 (overlapping cell 3 above and below): x-union [0.2, 0.5] + [0.7, 0.8].
  Mesh m = generateBlock(rectangleBlock(Eigen::Vector2d(0, 0), 1.0, 0.1, 10, 2));
  std::vector<double> ep(20, 0.0);
  for (int c : {2, 3, 7}) ep[c] = 0.01;
  for (int c : {13, 14}) ep[c] = 0.003;
  ep[5] = 0.002;  // at the threshold: not counted
  const PlasticZone zone = plasticZone(m, ep, 2e-3);
  EXPECT_EQ(zone.cells, 5);
  EXPECT_NEAR(zone.length, 0.4, 1e-12);
  EXPECT_NEAR(zone.area, 5 * 0.1 * 0.05, 1e-12);
  EXPECT_EQ(plasticZone(m, std::vector<double>(20, 0.0), 2e-3).cells, 0);
}
