#pragma once
// The participant's state machine (docs/protocol.md §5), without sockets: serve() feeds it decoded requests and
// sends back what it returns. It checks that each request is legal now, calls the Solver, builds the reply. With a
// secret it first waits for an authenticated HELLO (docs/protocol.md "Authentication"): until then every request
// is refused with ERROR unauthorized and changes nothing.

#include <optional>

#include "common/Error.hpp"
#include "protocol/Message.hpp"
#include "protocol/Participant.hpp"

namespace pfsi::protocol {

class ParticipantSession {
 public:
  /// `secret`: the HMAC key of the run (common/SecretFile.hpp); empty = no authentication (ipc:// only).
  ParticipantSession(ParticipantInfo info, Solver& solver, std::string secret = {});

  /// The reply to `request` (WELCOME, OK, RESULT, BYE, PONG or ERROR); nullopt for an ERROR, which is never
  /// answered (logged if it comes from the coupler; serve() logs a stranger's).
  std::optional<Message> handle(const Message& request);
  /// The ERROR reply to a request that failed decoding (ERROR unauthorized before the authenticated HELLO). A
  /// version mismatch before an (authenticated, with a secret) handshake also ends the session with
  /// ExitCode::BadInput.
  Message refuse(const DecodeError& error);
  /// ERROR busy, to a peer other than the coupler; `replyTo`: the stranger's seq, when it could be read.
  Message busy(std::optional<std::int64_t> replyTo);

  /// True without a secret; with one, once a HELLO carried the right auth.
  bool authenticated() const { return m_secret.empty() || m_authenticated; }
  bool handshakeDone() const { return m_state != State::AwaitHello && m_state != State::Finished; }
  bool finished() const { return m_state == State::Finished; }
  /// Ok after SHUTDOWN, BadInput after a handshake mismatch.
  ExitCode exitCode() const { return m_exitCode; }

 private:
  enum class State { AwaitHello, Idle, InStep, Finished };
  Message reply(MessageType type, const Message& request, Json fields = Json::object());
  Message error(const char* code, const std::string& why, std::optional<std::int64_t> replyTo);
  Message onHello(const Message& request);
  /// Why `hello` fails authentication (missing or malformed nonce or auth, wrong auth), or nullopt if it passes.
  std::optional<std::string> helloAuthFailure(const Message& hello) const;
  Message onBeginStep(const Message& request);
  Message onSolve(const Message& request);
  Message onAcceptOrReject(const Message& request);
  Message onOutput(const Message& request);
  Message onCheckpoint(const Message& request);
  Message onRestore(const Message& request);
  Message onShutdown(const Message& request);
  void finish(ExitCode code);

  ParticipantInfo m_info;
  Solver& m_solver;
  std::string m_secret;
  bool m_authenticated = false;
  State m_state = State::AwaitHello;
  ExitCode m_exitCode = ExitCode::Ok;
  std::int64_t m_seq = 0;
  std::size_t m_nodes = 0;
  std::int64_t m_step = -1;  ///< step begun (InStep)
  std::int64_t m_lastAccepted = -1;
  bool m_begun = false;  ///< a BEGIN_STEP was served (RESTORE only before it)
  std::int64_t m_lastIteration = -1;
  bool m_lastSolveConverged = false;
  /// Wall time inside the Solver per request kind (s), reported as "session_timings" in the BYE summary: the
  /// participant's own work, to be told apart from the communication the coupler sees on top of it.
  double m_solveSeconds = 0.0, m_stepSeconds = 0.0, m_outputSeconds = 0.0;
  long m_solveRequests = 0;
};

}  // namespace pfsi::protocol
