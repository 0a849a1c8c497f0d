#pragma once
// What the two test participants share: the command line of docs/scene.md (--scene/--out/--serve/--check), the
// interface, output files (history_<component>.csv, summary_<component>.json, <component>.pvd), fault injection
// for the failure tests, and a standalone time loop. Each mock only supplies its physics (MockStructure.cpp,
// MockFluid.cpp).

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/Csv.hpp"
#include "common/Json.hpp"
#include "common/Vtu.hpp"
#include "protocol/Participant.hpp"
#include "tests/integration/MockPhysics.hpp"

namespace pfsi::mock {

/// A deliberate failure, from the section's "fault": {"step": n, "mode": ..., "count": k}. From step n on, the
/// first k SOLVEs return not_converged (the coupler cuts dt), or the first SOLVE aborts the process (crash) or
/// never returns while heartbeats go on (hang).
struct Fault {
  enum class Mode { None, NotConverged, Crash, Hang };
  Mode mode = Mode::None;
  std::int64_t step = 0;
  int count = 1;
  bool atAccept = false;  ///< "at": "accept": crash while handling the ACCEPT of `step` (mode crash only)
};
Fault readFault(const JsonView& section);

class MockSolver : public protocol::Solver {
 public:
  /// Reads the settings every mock has: interface_nodes (default 8), length (1 m), solve_delay (0 s), fault.
  MockSolver(const JsonView& section, std::string component, std::vector<std::string> historyColumns);

  std::size_t nodeCount() const { return m_mesh.nodeCount(); }
  const std::string& component() const { return m_component; }
  /// Open history_<component>.csv and the ParaView series in `outDir`.
  void open(const std::string& outDir);

  protocol::InterfaceMesh interfaceMesh() override { return m_mesh; }
  void beginStep(std::int64_t step, double t, double dt) override;
  protocol::SolveResult solve(std::int64_t step, int iteration, const protocol::FieldMap& inputs) override;
  void acceptStep() override;
  void rejectStep() override;
  void writeOutput(double t) override;
  Json finalSummary() override;

  /// Inputs of a standalone run (no coupler): the mock's own idea of the other side.
  virtual protocol::FieldMap standaloneInputs() const = 0;
  /// Write summary_<component>.json with `status` ("ok", "numerical_failure", "participant_lost").
  void writeSummary(const std::string& status);

 protected:
  /// Outputs for `inputs` from the checkpoint (degree of freedom j = 2·node + direction).
  virtual protocol::FieldMap compute(const protocol::FieldMap& inputs) = 0;
  /// Make the last computed state the new checkpoint.
  virtual void commit() = 0;
  /// History values after the columns time, step, dt, solves.
  virtual std::vector<double> historyValues() const = 0;
  /// Point data of the ParaView output.
  virtual void addOutputFields(VtuGrid& grid) const = 0;
  virtual Json metrics() const = 0;

  double dt() const { return m_dt; }
  /// Field `name` of `inputs` with 2 values per node; throws InputError otherwise.
  const std::vector<double>& input(const protocol::FieldMap& inputs, const std::string& name) const;

 private:
  protocol::InterfaceMesh m_mesh;
  std::string m_component, m_outDir;
  std::vector<std::string> m_historyColumns;
  double m_solveDelay = 0.0;
  Fault m_fault;
  int m_faultsInjected = 0;
  std::int64_t m_step = 0, m_stepsAccepted = 0, m_totalSolves = 0;
  int m_stepSolves = 0;
  double m_time = 0.0, m_dt = 0.0;
  CsvWriter m_history;
  std::optional<PvdSeries> m_series;
};

using MockFactory = std::function<std::unique_ptr<MockSolver>(const JsonView& section)>;

/// main() of a mock: `--check` prints {"ok": true, "interface_nodes": N}; `--serve EP` serves the coupler
/// (protocol::serve); otherwise a standalone run over the scene's time section. Bad input -> message, exit 2.
int runMock(int argc, char** argv, const protocol::ParticipantInfo& info, const std::string& sectionName,
            const MockFactory& factory);

}  // namespace pfsi::mock
