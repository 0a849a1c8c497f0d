#pragma once
// What the coupling loop needs from a solver process. One implementation talks to a real process
// (RemoteCouplingParticipant, over protocol/Client.hpp); unit tests drive the loop with in-process fakes.
// Every call may throw protocol::ParticipantLost (the process is gone) or protocol::ProtocolError (it answered
// ERROR or an invalid message).

#include <cstdint>
#include <string>

#include "protocol/Client.hpp"
#include "protocol/Participant.hpp"

namespace pfsi::coupler {

class CouplingParticipant {
 public:
  virtual ~CouplingParticipant() = default;
  /// How messages name it ("fluid_pfem").
  virtual const std::string& name() const = 0;
  /// Connect, check the role, and return the participant's interface mesh.
  virtual protocol::InterfaceMesh handshake() = 0;
  virtual void beginStep(std::int64_t step, double t, double dt) = 0;
  virtual protocol::SolveResult solve(std::int64_t step, int iteration, const protocol::FieldMap& inputs) = 0;
  virtual void accept(std::int64_t step) = 0;
  virtual void reject(std::int64_t step) = 0;
  virtual void output(std::int64_t step, double t) = 0;
  /// Send a BEGIN_STEP, ACCEPT, REJECT or OUTPUT and return before it is done, so that the coupler can have both
  /// participants work on one at once; awaitReply() returns when it is done. By default post() only records the
  /// request and awaitReply() makes the blocking call above (in-process fakes); a remote participant sends at once.
  virtual void post(const protocol::ControlRequest& request) { m_posted = request; }
  virtual void awaitReply();
  /// Stop the participant and return its final summary. Never throws.
  virtual Json shutdown() = 0;

 private:
  protocol::ControlRequest m_posted;
};

inline void CouplingParticipant::awaitReply() {
  using Kind = protocol::ControlRequest::Kind;
  switch (m_posted.kind) {
    case Kind::BeginStep: beginStep(m_posted.step, m_posted.t, m_posted.dt); break;
    case Kind::Accept: accept(m_posted.step); break;
    case Kind::Reject: reject(m_posted.step); break;
    case Kind::Output: output(m_posted.step, m_posted.t); break;
  }
}

}  // namespace pfsi::coupler
