#pragma once
// Mapping between the structure's and the fluid's interface nodes (2D). Displacements are interpolated
// consistently, d_f = M d_s (rows of M sum to 1); forces are mapped with the transpose, f_s = Mᵀ f_f, so that the
// total force Σ f and the virtual work Σ f·d are the same on both sides.

#include <cstdint>
#include <vector>

#include "protocol/Participant.hpp"

namespace pfsi::coupler {

class InterfaceMapping {
 public:
  struct Weight {
    std::size_t fluidNode;
    std::size_t structureNode;
    double value;
  };
  InterfaceMapping(std::size_t fluidNodes, std::size_t structureNodes, std::vector<Weight> weights);

  std::size_t fluidNodes() const { return m_fluidNodes; }
  std::size_t structureNodes() const { return m_structureNodes; }
  const std::vector<Weight>& weights() const { return m_weights; }

  /// d_f = M d_s for a nodal field of `components` values per node (structure → fluid); `structureValues` holds
  /// components·structureNodes() values.
  std::vector<double> toFluid(const double* structureValues, int components = 2) const;
  std::vector<double> toFluid(const std::vector<double>& structureValues, int components = 2) const;
  /// f_s = Mᵀ f_f (fluid → structure), the conservative transpose.
  std::vector<double> toStructure(const double* fluidValues, int components = 2) const;
  std::vector<double> toStructure(const std::vector<double>& fluidValues, int components = 2) const;

 private:
  std::size_t m_fluidNodes, m_structureNodes;
  std::vector<Weight> m_weights;
  bool m_identity;  ///< M = I (matching meshes listed in the same order): mapping is a copy
};

/// Check that a mesh is well formed (2 coordinates per node, segment indices in range); throws InputError
/// naming `who` ("fluid interface mesh").
void validateInterfaceMesh(const protocol::InterfaceMesh& mesh, const std::string& who);

/// Matching node sets: fluid node i takes the structure node with the same id, whose coordinates must agree to
/// `tolerance` (m). Different node counts, an unknown id or distant coordinates throw InputError("coupling.mapping").
InterfaceMapping matchingMapping(const protocol::InterfaceMesh& fluid, const protocol::InterfaceMesh& structure,
                                 double tolerance);

/// Non-matching 2D polylines: each fluid node is projected onto the closest structure segment, the parameter
/// clamped to [0, 1] (a node beyond the end maps to the end node), with weights (1 − ξ, ξ) on its two nodes.
/// The structure mesh needs at least one segment.
InterfaceMapping nonMatchingMapping(const protocol::InterfaceMesh& fluid, const protocol::InterfaceMesh& structure);

/// Non-matching 2D polylines, averaged over each fluid node's share of the fluid wall (a mortar-type pair):
/// W_ij = ∫ N_i^f N_j^s ds / ∫ N_i^f ds over the fluid polyline, with N^f the fluid's hat functions on its
/// `segments` and N^s the structure's, evaluated at the closest-point projection (2-point Gauss on pieces no
/// longer than half the shortest structure segment). d_f = W d_s and f_s = Wᵀ f_f: rows of W sum to 1 (rigid
/// motions exact), total force and virtual work are preserved as with "nonmatching", but a fluid node's force is
/// spread over the structure nodes under its share of the wall instead of landing on one or two of them (a
/// structure finer than the fluid gets a smooth load, not point loads). A fluid node on no fluid segment is
/// projected as in "nonmatching".
InterfaceMapping mortarMapping(const protocol::InterfaceMesh& fluid, const protocol::InterfaceMesh& structure);

}  // namespace pfsi::coupler
