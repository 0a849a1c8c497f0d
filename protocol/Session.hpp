#pragma once
// The participant's state machine (docs/protocol.md §5), without sockets: serve() feeds it decoded requests and
// sends back what it returns. It checks that each request is legal now, calls the Solver, builds the reply.

#include <optional>

#include "common/Error.hpp"
#include "protocol/Message.hpp"
#include "protocol/Participant.hpp"

namespace pfsi::protocol {

class ParticipantSession {
 public:
  ParticipantSession(ParticipantInfo info, Solver& solver);

  /// The reply to `request` (WELCOME, OK, RESULT, BYE, PONG or ERROR); nullopt for an ERROR from the coupler,
  /// which is logged and never answered.
  std::optional<Message> handle(const Message& request);
  /// The ERROR reply to a request that failed decoding. A version mismatch before the handshake also ends the
  /// session with ExitCode::BadInput.
  Message refuse(const DecodeError& error);

  bool handshakeDone() const { return m_state != State::AwaitHello && m_state != State::Finished; }
  bool finished() const { return m_state == State::Finished; }
  /// Ok after SHUTDOWN, BadInput after a handshake mismatch.
  ExitCode exitCode() const { return m_exitCode; }

 private:
  enum class State { AwaitHello, Idle, InStep, Finished };
  Message reply(MessageType type, const Message& request, Json fields = Json::object());
  Message error(const char* code, const std::string& why, std::optional<std::int64_t> replyTo);
  Message onHello(const Message& request);
  Message onBeginStep(const Message& request);
  Message onSolve(const Message& request);
  Message onAcceptOrReject(const Message& request);
  Message onOutput(const Message& request);
  Message onShutdown(const Message& request);
  void finish(ExitCode code);

  ParticipantInfo m_info;
  Solver& m_solver;
  State m_state = State::AwaitHello;
  ExitCode m_exitCode = ExitCode::Ok;
  std::int64_t m_seq = 0;
  std::size_t m_nodes = 0;
  std::int64_t m_step = -1;  ///< step begun (InStep)
  std::int64_t m_lastAccepted = -1;
  std::int64_t m_lastIteration = -1;
  bool m_lastSolveConverged = false;
  /// Wall time inside the Solver per request kind (s), reported as "session_timings" in the BYE summary: the
  /// participant's own work, to be told apart from the communication the coupler sees on top of it.
  double m_solveSeconds = 0.0, m_stepSeconds = 0.0, m_outputSeconds = 0.0;
  long m_solveRequests = 0;
};

}  // namespace pfsi::protocol
