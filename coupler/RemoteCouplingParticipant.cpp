#include "coupler/RemoteCouplingParticipant.hpp"

#include "common/Log.hpp"

namespace pfsi::coupler {

RemoteCouplingParticipant::RemoteCouplingParticipant(const std::string& name, const std::string& endpoint,
                                                     protocol::Role role)
    : m_remote(name, endpoint, role) {}

const std::string& RemoteCouplingParticipant::name() const { return m_remote.name(); }

protocol::InterfaceMesh RemoteCouplingParticipant::handshake() {
  protocol::HandshakeReply reply = m_remote.handshake();
  logInfo("connected to " + name() + ": " + reply.info.solverName + " " + reply.info.solverVersion + ", " +
          std::to_string(reply.mesh.nodeCount()) + " interface nodes");
  return std::move(reply.mesh);
}

void RemoteCouplingParticipant::beginStep(std::int64_t step, double t, double dt) { m_remote.beginStep(step, t, dt); }

protocol::SolveResult RemoteCouplingParticipant::solve(std::int64_t step, int iteration,
                                                       const protocol::FieldMap& inputs) {
  return m_remote.solve(step, iteration, inputs);
}

void RemoteCouplingParticipant::accept(std::int64_t step) { m_remote.accept(step); }
void RemoteCouplingParticipant::reject(std::int64_t step) { m_remote.reject(step); }
void RemoteCouplingParticipant::output(std::int64_t step, double t) { m_remote.output(step, t); }
void RemoteCouplingParticipant::post(const protocol::ControlRequest& request) { m_remote.post(request); }
void RemoteCouplingParticipant::awaitReply() { m_remote.awaitReply(); }
Json RemoteCouplingParticipant::shutdown() { return m_remote.shutdown(); }

}  // namespace pfsi::coupler
