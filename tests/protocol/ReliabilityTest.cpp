// Issue 18, "Reliability and security", protocol part (ctest label `reliability`): the authenticated handshake
// (docs/protocol.md "Authentication"), frame and decode limits that follow the interface (§1, §3), the nesting
// depth of headers (§3), and the seq of the refusals sent to strangers (§1).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <thread>

#include "TestSolver.hpp"
#include "common/Error.hpp"
#include "common/SecretFile.hpp"
#include "protocol/Auth.hpp"
#include "protocol/Client.hpp"
#include "protocol/Session.hpp"
#include "protocol/Transport.hpp"

namespace pfsi::protocol {
namespace {

using namespace std::chrono_literals;
using test::clientOptions;
using test::kSecret;
using test::serveOptions;
using test::SpringSolver;

const std::string kOtherSecret = "ffeeddccbbaa99887766554433221100ffeeddccbbaa99887766554433221100";

ParticipantInfo fluidInfo() { return {"spring_fluid", "1.0", Role::Fluid, 2}; }

Message make(MessageType type, std::int64_t seq, Json fields = Json::object()) {
  Message m;
  m.type = type;
  m.seq = seq;
  m.fields = std::move(fields);
  return m;
}

/// A HELLO for `role`, authenticated with `key` when one is given (the nonce is fresh; `nonce` gets it).
Message hello(std::int64_t seq, const std::string& role, const std::string& key = {}, std::string* nonce = nullptr) {
  Message m = make(MessageType::Hello, seq,
                   {{"role", role}, {"dimension", 2}, {"solver_name", "raw"}, {"solver_version", "0"}});
  if (!key.empty()) {
    const std::string fresh = randomNonce();
    m.fields["nonce"] = fresh;
    m.fields["auth"] = helloAuth(key, role, fresh);
    if (nonce) *nonce = fresh;
  }
  return m;
}

/// A hand-written coupler: a DEALER that sends whatever frames it is given.
struct RawCoupler {
  explicit RawCoupler(const std::string& endpoint) : dealer(context, ZMQ_DEALER), monitor(context, dealer) {
    dealer.set(zmq::sockopt::linger, 0);
    dealer.connect(endpoint);
  }
  void sendFrames(const std::vector<std::string>& frames) {
    std::vector<std::string> all{""};
    all.insert(all.end(), frames.begin(), frames.end());
    for (std::size_t i = 0; i < all.size(); ++i)
      dealer.send(zmq::buffer(all[i]), i + 1 < all.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
  }
  void send(const Message& m) { sendFrames(encodeToBuffers(m)); }
  /// The next reply, decoded; nullopt if none comes within `wait`.
  std::optional<Message> receive(std::chrono::milliseconds wait = 10s) {
    Frames frames;
    if (!receiveFrames(dealer, frames, wait)) return std::nullopt;
    return decodeFrames(frames, 1, {});
  }
  Message request(const Message& m) {
    send(m);
    auto reply = receive();
    if (!reply) throw std::runtime_error(std::string("no reply to ") + toString(m.type));
    return *reply;
  }
  zmq::context_t context{1};
  zmq::socket_t dealer;
  ConnectionMonitor monitor;
};

/// serve() on a thread over tcp:// (with the tests' secret unless `options` says otherwise).
struct Served {
  explicit Served(std::size_t nodes, ServeOptions options = serveOptions(), std::string at = freeLoopbackEndpoint())
      : solver(nodes), endpoint(std::move(at)) {
    exitCode =
        std::async(std::launch::async, [this, options] { return serve(fluidInfo(), endpoint, solver, options); });
  }
  int join() { return exitCode.get(); }
  SpringSolver solver;
  std::string endpoint;
  std::future<int> exitCode;
};

void expectRefusal(const Message& reply, const char* code, std::optional<std::int64_t> replyTo) {
  ASSERT_EQ(reply.type, MessageType::Error) << toString(reply.type);
  EXPECT_EQ(reply.fields.at("code"), code) << reply.fields.dump();
  if (replyTo)
    EXPECT_EQ(reply.fields.value("reply_to", Json()), *replyTo) << reply.fields.dump();
  else
    EXPECT_FALSE(reply.fields.contains("reply_to")) << reply.fields.dump();
}

/// A full coupled session against `endpoint` with the right secret: handshake, one step, shutdown.
void runRealCoupler(const std::string& endpoint, std::size_t nodes) {
  RemoteParticipant fluid("spring_fluid", endpoint, Role::Fluid, clientOptions());
  EXPECT_EQ(fluid.handshake().mesh.nodeCount(), nodes);
  fluid.beginStep(1, 0.0, 1e-3);
  FieldMap in;
  in["displacement"] = Field{2, std::vector<double>(2 * nodes, 1e-3)};
  in["velocity"] = Field{2, std::vector<double>(2 * nodes, 0.0)};
  EXPECT_EQ(fluid.solve(1, 0, in).status, SolveStatus::Converged);
  fluid.accept(1);
  EXPECT_FALSE(fluid.shutdown().empty());
}

// ---------------------------------------------------------------------------------------------------------------
// Authentication

TEST(Authentication, HmacSha256IsOpenSslsAndTheAuthStringsAreTheDocumentedOnes) {
  // RFC 4231, test case 2.
  EXPECT_EQ(hmacSha256Hex("Jefe", "what do ya want for nothing?"),
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
  // The test vector of docs/protocol.md §12.
  std::string ab;
  for (int i = 0; i < 32; ++i) ab += "ab";
  EXPECT_EQ(helloAuth(kSecret, "fluid", ab), "9dec9bc9a790d6f18ce3b929d514f7e785890c757e31d70fb9017a183fc3c774");
  EXPECT_EQ(welcomeAuth(kSecret, "fluid", ab), "7538fe574eee82412f077c1d20a0feb5344290af11622afaaf5a62f2af22e227");
  const std::string nonce(64, 'a');
  EXPECT_EQ(helloAuth(kSecret, "fluid", nonce), hmacSha256Hex(kSecret, "pfsi/1 HELLO fluid " + nonce));
  EXPECT_EQ(welcomeAuth(kSecret, "structure", nonce), hmacSha256Hex(kSecret, "pfsi/1 WELCOME structure " + nonce));
  const std::string a = randomNonce(), b = randomNonce();
  EXPECT_TRUE(isLowercaseHex(a, kNonceHexDigits)) << a;
  EXPECT_NE(a, b);
  EXPECT_TRUE(equalInConstantTime(a, a));
  EXPECT_FALSE(equalInConstantTime(a, b));
  EXPECT_FALSE(equalInConstantTime(a, a.substr(1)));
  EXPECT_TRUE(servableWithoutSecret("ipc:///tmp/x.sock"));
  EXPECT_FALSE(servableWithoutSecret("tcp://127.0.0.1:5601"));
}

TEST(Authentication, SecretFilesAreReadAndBadOnesRefusedNamingTheOption) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / ("pfsi_secret_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text, mode_t mode) {
    const std::string path = (dir / name).string();
    std::ofstream(path) << text;
    ::chmod(path.c_str(), mode);
    return path;
  };
  const auto refusal = [](const std::string& path) {
    try {
      readSecretFile(path);
    } catch (const InputError& e) {
      EXPECT_EQ(e.field().rfind("--secret-file", 0), 0u) << e.field();
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(readSecretFile(write("good", kSecret + "\n", 0600)), kSecret);
  EXPECT_EQ(readSecretFile(write("short_ok", kSecret.substr(0, 32), 0400)), kSecret.substr(0, 32));
  EXPECT_NE(refusal((dir / "missing").string()).find("cannot open"), std::string::npos);
  EXPECT_NE(refusal(write("group", kSecret + "\n", 0640)).find("group or others (mode 0640)"), std::string::npos);
  EXPECT_NE(refusal(write("other", kSecret + "\n", 0604)).find("group or others"), std::string::npos);
  EXPECT_NE(refusal(write("short", kSecret.substr(0, 31) + "\n", 0600)).find("holds 31 hex digits, at least 32"),
            std::string::npos);
  EXPECT_NE(refusal(write("upper", "ABCDEF" + kSecret + "\n", 0600)).find("lowercase hex"), std::string::npos);
  EXPECT_NE(refusal(dir.string()).find("not a regular file"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Authentication, TcpWithoutASecretRefusesToStart) {
  SpringSolver solver(2);
  ServeOptions options;
  options.firstContactTimeout = 300ms;  // were it served, it would end with ParticipantLost, not BadInput
  EXPECT_EQ(serve(fluidInfo(), freeLoopbackEndpoint(), solver, options), static_cast<int>(ExitCode::BadInput));
}

TEST(Authentication, IpcWithoutASecretIsServedUnauthenticated) {
  Served served(3, ServeOptions{}, test::ipcEndpoint());
  RemoteParticipant fluid("spring_fluid", served.endpoint, Role::Fluid);  // no secret either
  EXPECT_EQ(fluid.handshake().mesh.nodeCount(), 3u);
  fluid.shutdown();
  EXPECT_EQ(served.join(), 0);
}

// Before the authenticated HELLO a participant answers nothing but ERROR unauthorized, numbered by its own counter
// and naming the request when its seq could be read, and nothing changes: not SHUTDOWN, not a version mismatch,
// not a HELLO for the wrong role with a wrong auth. Then the real coupler runs.
TEST(Authentication, BeforeTheAuthenticatedHelloEveryMessageGetsOnlyUnauthorized) {
  Served served(2);
  RawCoupler stranger(served.endpoint);
  std::int64_t seq = 0;
  const auto refusedAs = [&](const Message& reply, std::optional<std::int64_t> replyTo) {
    expectRefusal(reply, errc::kUnauthorized, replyTo);
    EXPECT_EQ(reply.seq, ++seq) << "every message the participant sends is numbered";
  };
  refusedAs(stranger.request(make(MessageType::Ping, 1)), 1);
  refusedAs(stranger.request(make(MessageType::Shutdown, 2)), 2);
  refusedAs(stranger.request(make(MessageType::BeginStep, 3, {{"step", 1}, {"t", 0.0}, {"dt", 1e-3}})), 3);
  stranger.sendFrames({"{\"protocol\": \"pfsi/1\", "});
  refusedAs(*stranger.receive(), std::nullopt);
  stranger.sendFrames({"{\"protocol\": \"pfsi/2\", \"type\": \"HELLO\", \"seq\": 5}"});
  refusedAs(*stranger.receive(), 5);
  Message reply = stranger.request(hello(6, "fluid"));
  refusedAs(reply, 6);
  EXPECT_NE(reply.fields.at("message").get<std::string>().find("--secret-file"), std::string::npos);
  reply = stranger.request(hello(7, "fluid", kOtherSecret));
  refusedAs(reply, 7);
  EXPECT_NE(reply.fields.at("message").get<std::string>().find("does not match"), std::string::npos);
  refusedAs(stranger.request(hello(8, "structure", kOtherSecret)), 8);  // not role_mismatch: nothing is looked at
  Message forged = hello(9, "fluid", kSecret);
  forged.fields["auth"] =
      helloAuth(kSecret, "structure", forged.fields["nonce"].get<std::string>());  // signed for another role
  refusedAs(stranger.request(forged), 9);
  EXPECT_EQ(served.exitCode.wait_for(0s), std::future_status::timeout) << "the participant stopped";
  EXPECT_EQ(served.solver.begun, 0);

  runRealCoupler(served.endpoint, 2);
  EXPECT_EQ(served.join(), 0);
  EXPECT_EQ(served.solver.begun, 1);
}

// The session alone: only once a HELLO is authenticated are its role and version looked at (a mismatch then ends
// the participant, exit 2, as without a secret); before, nothing ends it.
TEST(Authentication, TheSessionComparesRolesOnlyAfterTheAuthOfTheHello) {
  SpringSolver solver(2);
  ParticipantSession session(fluidInfo(), solver, kSecret);
  EXPECT_FALSE(session.authenticated());
  Message refused = session.refuse(DecodeError(errc::kVersionMismatch, "pfsi/2", 1));
  EXPECT_EQ(refused.fields.at("code"), errc::kUnauthorized);
  EXPECT_FALSE(session.finished()) << "an unauthenticated version mismatch ended the session";
  refused = *session.handle(hello(2, "structure", kOtherSecret));
  EXPECT_EQ(refused.fields.at("code"), errc::kUnauthorized);
  EXPECT_FALSE(session.finished());
  EXPECT_FALSE(session.handle(make(MessageType::Error, 3, {{"code", "x"}, {"message", "y"}})).has_value());
  const Message mismatch = *session.handle(hello(4, "structure", kSecret));
  EXPECT_TRUE(session.authenticated());
  EXPECT_EQ(mismatch.fields.at("code"), errc::kRoleMismatch);
  EXPECT_TRUE(session.finished());
  EXPECT_EQ(session.exitCode(), ExitCode::BadInput);
  EXPECT_EQ(mismatch.seq, 3);  // two refusals before it; the dropped ERROR sent nothing
}

// The WELCOME proves the participant holds the secret: HMAC over "pfsi/1 WELCOME <role> <the HELLO's nonce>".
TEST(Authentication, TheWelcomeAnswersTheNonceOfTheHello) {
  Served served(2);
  RawCoupler coupler(served.endpoint);
  std::string nonce;
  const Message welcome = coupler.request(hello(1, "fluid", kSecret, &nonce));
  ASSERT_EQ(welcome.type, MessageType::Welcome) << welcome.fields.dump();
  EXPECT_EQ(welcome.fields.at("auth"), welcomeAuth(kSecret, "fluid", nonce));
  EXPECT_EQ(coupler.request(make(MessageType::Ping, 2)).type, MessageType::Pong);
  EXPECT_EQ(coupler.request(make(MessageType::Shutdown, 3)).type, MessageType::Bye);
  EXPECT_EQ(served.join(), 0);
}

// A stranger's HELLO (unauthenticated) no longer takes the participant: the first authenticated HELLO does, and the
// stranger is then turned away (busy).
TEST(Authentication, TheFirstAuthenticatedHelloFixesTheCoupler) {
  Served served(2);
  RawCoupler stranger(served.endpoint);
  expectRefusal(stranger.request(hello(1, "fluid")), errc::kUnauthorized, 1);
  {
    RemoteParticipant fluid("spring_fluid", served.endpoint, Role::Fluid, clientOptions());
    fluid.handshake();
    const Message busy = stranger.request(make(MessageType::Ping, 2));
    expectRefusal(busy, errc::kBusy, 2);
    EXPECT_EQ(busy.seq, 3) << "unauthorized 1, WELCOME 2, busy 3";
    fluid.shutdown();
  }
  EXPECT_EQ(served.join(), 0);
}

TEST(Authentication, ACouplerWithoutTheSecretFailsClearlyAndTheParticipantServesOn) {
  Served served(2);
  {
    RemoteParticipant unauthenticated("spring_fluid", served.endpoint, Role::Fluid);
    try {
      unauthenticated.handshake();
      FAIL() << "a coupler without the secret was served";
    } catch (const HandshakeError& e) {
      EXPECT_NE(std::string(e.what()).find("[unauthorized]"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("start the coupler with the run's --secret-file"), std::string::npos)
          << e.what();
    }
  }
  {
    ClientOptions other;
    other.secret = kOtherSecret;
    RemoteParticipant wrong("spring_fluid", served.endpoint, Role::Fluid, other);
    try {
      wrong.handshake();
      FAIL() << "a coupler with another secret was served";
    } catch (const HandshakeError& e) {
      EXPECT_NE(std::string(e.what()).find("does not match"), std::string::npos) << e.what();
    }
  }
  runRealCoupler(served.endpoint, 2);
  EXPECT_EQ(served.join(), 0);
}

/// A fake participant on a raw ROUTER: answers the HELLO with `welcome(hello)` and returns what the coupler sends next.
Message fakeParticipant(zmq::socket_t& router, const std::function<Message(const Message&)>& welcome) {
  Frames frames;
  if (!receiveFrames(router, frames, 10s)) throw std::runtime_error("no HELLO");
  const std::string peer(static_cast<const char*>(frames[0].data()), frames[0].size());
  sendMessage(router, peer, welcome(decodeFrames(frames, 2, {})));
  if (!receiveFrames(router, frames, 10s)) throw std::runtime_error("nothing after the WELCOME");
  return decodeFrames(frames, 2, {});
}

Message fakeWelcome(const Message& hello, const std::optional<std::string>& auth) {
  Message m = make(
      MessageType::Welcome, 1,
      {{"reply_to", hello.seq}, {"role", "fluid"}, {"dimension", 2}, {"solver_name", "fake"}, {"solver_version", "0"}});
  if (auth) m.fields["auth"] = *auth;
  m.arrays = welcomeArrays(InterfaceMesh{{1, 2}, {0, 0, 1, 0}, {0, 1}});
  return m;
}

// The coupler refuses a participant that cannot prove it holds the secret (an impostor bound at the endpoint, or a
// participant started without --secret-file): ERROR unauthorized to it, HandshakeError (exit 2).
TEST(Authentication, TheCouplerRefusesAWelcomeThatDoesNotAuthenticate) {
  struct Case {
    const char* what;
    std::function<std::optional<std::string>(const Message&)> auth;
    const char* expected;
  };
  const std::vector<Case> cases = {
      {"no auth", [](const Message&) { return std::nullopt; }, "WELCOME without auth"},
      {"auth with another secret",
       [](const Message& h) { return welcomeAuth(kOtherSecret, "fluid", h.fields.at("nonce").get<std::string>()); },
       "does not match"},
      {"the HELLO's auth echoed", [](const Message& h) { return h.fields.at("auth").get<std::string>(); },
       "does not match"},
      {"auth for an old nonce", [](const Message&) { return welcomeAuth(kSecret, "fluid", std::string(64, '0')); },
       "does not match"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    zmq::context_t context(1);
    zmq::socket_t router(context, ZMQ_ROUTER);
    router.set(zmq::sockopt::linger, 0);
    const std::string endpoint = freeLoopbackEndpoint();
    router.bind(endpoint);
    auto fake = std::async(std::launch::async, [&] {
      return fakeParticipant(router, [&](const Message& h) { return fakeWelcome(h, c.auth(h)); });
    });
    RemoteParticipant fluid("fake", endpoint, Role::Fluid, clientOptions());
    try {
      fluid.handshake();
      ADD_FAILURE() << "an unauthenticated WELCOME was accepted";
    } catch (const HandshakeError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << e.what();
    }
    expectRefusal(fake.get(), errc::kUnauthorized, 1);
  }
  // A real participant served without a secret (ipc://) does not authenticate either.
  Served unauthenticated(2, ServeOptions{}, test::ipcEndpoint());
  {
    RemoteParticipant fluid("spring_fluid", unauthenticated.endpoint, Role::Fluid, clientOptions());
    EXPECT_THROW(fluid.handshake(), HandshakeError);
  }
  EXPECT_EQ(unauthenticated.join(),
            static_cast<int>(ExitCode::ParticipantLost));  // its coupler went away after the WELCOME
}

// The Python participant library (tools/participants/pfsi_participant/) and the C++ coupler agree on the HMACs.
TEST(Authentication, ThePythonParticipantAuthenticatesWithTheCoupler) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / ("pfsi_py_auth_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string secretFile = (dir / "secret").string(), scene = (dir / "scene.json").string();
  std::ofstream(secretFile) << kSecret << "\n";
  ::chmod(secretFile.c_str(), 0600);
  std::ofstream(scene) << R"({"name": "piston", "time": {"end": 0.1, "dt": 0.01},
    "structure": {"mass": 2.0, "stiffness": 50.0, "damping": 3.0, "direction": [0, 1],
                  "interface": [[0, 0], [0.5, 0], [1, 0]]}})";
  const std::string endpoint = freeLoopbackEndpoint(), out = (dir / "out").string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/usr/bin/python3", "python3", PFSI_RIGID_PISTON, "--scene", scene.c_str(), "--out", out.c_str(), "--serve",
            endpoint.c_str(), "--secret-file", secretFile.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ClientOptions options = clientOptions();
  options.connectTimeout = 20s;
  {
    ClientOptions withoutSecret = options;
    withoutSecret.secret.clear();
    RemoteParticipant unauthenticated("rigid_piston", endpoint, Role::Structure, withoutSecret);
    EXPECT_THROW(unauthenticated.handshake(), HandshakeError);
  }
  RemoteParticipant structure("rigid_piston", endpoint, Role::Structure, options);
  const HandshakeReply welcome = structure.handshake();
  EXPECT_EQ(welcome.info.solverName, "rigid_piston");
  EXPECT_EQ(welcome.mesh.nodeCount(), 3u);
  EXPECT_FALSE(structure.shutdown().empty());
  int status = 0;
  for (int i = 0; i < 100 && ::waitpid(pid, &status, WNOHANG) == 0; ++i) std::this_thread::sleep_for(100ms);
  if (::waitpid(pid, &status, WNOHANG) == 0) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    FAIL() << "rigid_piston did not exit after SHUTDOWN";
  }
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------------------------
// Frame and decode limits

TEST(FrameLimits, FollowTheInterface) {
  EXPECT_EQ(maxFrameBytes(0), 64u * 1024);
  EXPECT_EQ(maxFrameBytes(3), 64u * 1024);
  EXPECT_EQ(maxFrameBytes(256), 64u * 1024);  // 2 x 8 x 16 x 256 = 64 KiB
  EXPECT_EQ(maxFrameBytes(257), 128u * 1024);
  EXPECT_EQ(maxFrameBytes(10000), 2560u * 1024);
  EXPECT_EQ(maxFrameBytes(std::size_t{1} << 40), kMaxMessageBytes);
  EXPECT_EQ(interfaceLimits(3).maxMessageBytes, 16u * 64 * 1024);
  EXPECT_EQ(interfaceLimits(std::size_t{1} << 40).maxMessageBytes, kMaxMessageBytes);
  EXPECT_EQ(welcomeLimits().maxMessageBytes, 3 * kMaxWelcomeFrameBytes);
}

/// Peak resident memory of process `pid` (VmHWM of /proc/PID/status), bytes.
std::size_t peakResidentBytes(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stoul(line.substr(6)) * 1024;
  return 0;
}

// A stranger's 64 MiB frame, before any handshake, to a participant with a 3-node interface (frames up to 64 KiB):
// libzmq drops the connection on the frame's size, before allocating it, so the participant's peak memory does not
// move, the stranger gets no answer, and the real coupler is served as if nothing had happened. (Before: the whole
// frame was received, and refused only after.)
TEST(FrameLimits, AStrangersOversizedFrameIsDroppedBeforeItIsAllocated) {
  const std::string endpoint = freeLoopbackEndpoint();
  const pid_t pid = ::fork();  // no ZeroMQ context exists in this process between tests
  if (pid == 0) {
    SpringSolver solver(3);
    ::_exit(serve(fluidInfo(), endpoint, solver, serveOptions()));
  }
  std::size_t before = 0, after = 0;
  bool answered = true, dropped = false;
  {
    RawCoupler stranger(endpoint);
    expectRefusal(stranger.request(make(MessageType::Ping, 1)), errc::kUnauthorized, 1);  // it is serving
    before = peakResidentBytes(pid);
    stranger.sendFrames({encodeHeader(make(MessageType::Ping, 2)), std::string(std::size_t{64} << 20, '\1')});
    const auto deadline = std::chrono::steady_clock::now() + 30s;
    while (!dropped && std::chrono::steady_clock::now() < deadline) {
      answered = stranger.receive(100ms).has_value();
      if (answered) break;
      while (auto event = stranger.monitor.next()) dropped |= event->id == ZMQ_EVENT_DISCONNECTED;
    }
    after = peakResidentBytes(pid);
  }
  EXPECT_FALSE(answered) << "the oversized message was received and answered";
  EXPECT_TRUE(dropped) << "the stranger's connection was not closed";
  std::printf("participant peak memory: %.1f MB before the 64 MiB frame, %.1f MB after\n", before / 1e6, after / 1e6);
  EXPECT_LT(after, before + (std::size_t{16} << 20));
  runRealCoupler(endpoint, 3);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
}

// Once the WELCOME announced a 2-node interface, a RESULT carrying more array data than such an interface allows
// (16 arrays of 16 components x 2 nodes, with headroom: 1 MiB) is refused by the decoder, before its arrays are built.
TEST(FrameLimits, TheCouplerDecodesRepliesWithTheLimitsOfTheAnnouncedInterface) {
  zmq::context_t context(1);
  zmq::socket_t router(context, ZMQ_ROUTER);
  router.set(zmq::sockopt::linger, 0);
  const std::string endpoint = freeLoopbackEndpoint();
  router.bind(endpoint);
  auto fake = std::async(std::launch::async, [&] {
    Frames frames;
    receiveFrames(router, frames, 10s);  // HELLO
    const std::string peer(static_cast<const char*>(frames[0].data()), frames[0].size());
    sendMessage(router, peer, fakeWelcome(decodeFrames(frames, 2, {}), std::nullopt));
    receiveFrames(router, frames, 10s);  // SOLVE
    const Message solve = decodeFrames(frames, 2, {});
    Message result =
        make(MessageType::Result, 2,
             {{"reply_to", solve.seq}, {"step", 1}, {"iter", 0}, {"status", "converged"}, {"stats", Json::object()}});
    result.arrays["force"] = Field{2, std::vector<double>(4, 1.0)};
    result.arrays["junk"] = Field{16, std::vector<double>(16 * 8200, 0.0)};  // 1,049,600 bytes
    sendMessage(router, peer, std::move(result));
    receiveFrames(router, frames, 10s);
    return decodeFrames(frames, 2, {});
  });
  RemoteParticipant fluid("fake", endpoint, Role::Fluid);
  fluid.handshake();
  FieldMap in;
  in["displacement"] = Field{2, {0.0, 0.0, 0.0, 0.0}};
  try {
    fluid.solve(1, 0, in);
    FAIL() << "an oversized RESULT was accepted";
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("exceed the message size limit of 1048576 bytes"), std::string::npos)
        << e.what();
  }
  expectRefusal(fake.get(), errc::kBadMessage, 2);
}

// ---------------------------------------------------------------------------------------------------------------
// Header nesting depth

/// A BYE header whose summary holds `levels` nested arrays: nesting depth 2 + levels.
std::string deepByeHeader(int levels, std::int64_t replyTo = 1) {
  return "{\"protocol\":\"pfsi/1\",\"type\":\"BYE\",\"seq\":1,\"reply_to\":" + std::to_string(replyTo) +
         ",\"summary\":{\"deep\":" + std::string(static_cast<std::size_t>(levels), '[') +
         std::string(static_cast<std::size_t>(levels), ']') + "}}";
}

Message decodeHeader(const std::string& header) { return decode({FrameView{header.data(), header.size()}}); }

TEST(HeaderDepth, TheDecoderRefusesHeadersNestedDeeperThan32) {
  const Message at = decodeHeader(deepByeHeader(30));  // 32 levels: accepted, and it encodes again
  EXPECT_EQ(jsonDepth(at.fields), 32);
  EXPECT_EQ(decodeHeader(encodeHeader(at)).fields, at.fields);
  for (int levels : {31, 20000}) {
    SCOPED_TRACE(levels);
    try {
      decodeHeader(deepByeHeader(levels));
      ADD_FAILURE() << "a header nested " << levels + 2 << " levels deep was decoded";
    } catch (const DecodeError& e) {
      EXPECT_EQ(e.code(), errc::kBadMessage);
      EXPECT_STREQ(e.what(), "header nesting depth exceeds 32");
    }
  }
  const std::string deepArray = std::string(20000, '[') + std::string(20000, ']');
  EXPECT_THROW(decodeHeader(deepArray), DecodeError);
  EXPECT_EQ(peekSeq(FrameView{deepArray.data(), deepArray.size()}), std::nullopt);
}

TEST(HeaderDepth, TheEncoderRefusesAHeaderNoDecoderWouldTake) {
  Json deep = Json::array();
  for (int i = 0; i < 40; ++i) deep = Json::array({std::move(deep)});
  Message bye = make(MessageType::Bye, 1, {{"reply_to", 1}, {"summary", {{"deep", deep}}}});
  EXPECT_THROW(encodeHeader(bye), std::invalid_argument);
  bye.fields["summary"] = truncateDepth(bye.fields["summary"], kMaxHeaderDepth - 1);
  EXPECT_EQ(decodeHeader(encodeHeader(bye)).fields, bye.fields);
}

/// `levels` nested one-element arrays, built without recursion.
Json nested(int levels) {
  Json value = Json::array();
  for (int i = 1; i < levels; ++i) value = Json::array({std::move(value)});
  return value;
}

TEST(HeaderDepth, TruncateDepthBoundsAnyDepthWithoutRecursion) {
  const Json deep = {{"metrics", {{"impulse", 1.5}}}, {"deep", nested(100000)}};
  EXPECT_EQ(jsonDepth(deep), 100001);
  const Json bounded = truncateDepth(deep, 31);
  EXPECT_EQ(jsonDepth(bounded), 31);
  EXPECT_EQ(bounded.at("metrics"), deep.at("metrics"));
  const Json* inner = &bounded.at("deep");
  while (inner->is_array()) inner = &inner->at(0);
  EXPECT_EQ(*inner, kTruncatedJson);
  const Json shallow = {{"a", {1, 2, {{"b", nullptr}}}}, {"c", "d"}};
  EXPECT_EQ(truncateDepth(shallow, 31), shallow);
  EXPECT_EQ(jsonDepth(Json(3)), 0);
  EXPECT_EQ(jsonDepth(Json::object()), 1);
}

/// A solver whose final summary is 30,000 levels deep (what once made the coupler hang).
struct DeepSummarySolver : SpringSolver {
  using SpringSolver::SpringSolver;
  Json finalSummary() override { return {{"metrics", {{"solves", solved}}}, {"deep", nested(30000)}}; }
};

TEST(HeaderDepth, AParticipantBoundsADeepSummaryAndTheCouplerGetsTheRest) {
  DeepSummarySolver solver(2);
  const std::string endpoint = freeLoopbackEndpoint();
  auto served = std::async(std::launch::async, [&] { return serve(fluidInfo(), endpoint, solver, serveOptions()); });
  RemoteParticipant fluid("spring_fluid", endpoint, Role::Fluid, clientOptions());
  fluid.handshake();
  const Json summary = fluid.shutdown();
  EXPECT_EQ(served.get(), 0);
  EXPECT_LE(jsonDepth(summary), kMaxHeaderDepth - 1);
  EXPECT_EQ(summary.value("metrics", Json()), Json({{"solves", 0}}));
  EXPECT_TRUE(summary.contains("session_timings"));
  ASSERT_TRUE(summary.contains("deep"));
  const Json* inner = &summary.at("deep");
  while (inner->is_array() && !inner->empty()) inner = &inner->at(0);
  EXPECT_EQ(*inner, kTruncatedJson);
}

// A participant that sends a BYE nested 20,002 levels deep gets ERROR bad_message, and the coupler goes on without
// its summary (before: it took the summary, and pretty-printing it into summary_coupling.json did not end).
TEST(HeaderDepth, TheCouplerRefusesADeepByeSummary) {
  zmq::context_t context(1);
  zmq::socket_t router(context, ZMQ_ROUTER);
  router.set(zmq::sockopt::linger, 0);
  const std::string endpoint = freeLoopbackEndpoint();
  router.bind(endpoint);
  auto fake = std::async(std::launch::async, [&] {
    Frames frames;
    receiveFrames(router, frames, 10s);  // HELLO
    const std::string peer(static_cast<const char*>(frames[0].data()), frames[0].size());
    sendMessage(router, peer, fakeWelcome(decodeFrames(frames, 2, {}), std::nullopt));
    receiveFrames(router, frames, 10s);  // SHUTDOWN
    const std::string bye = deepByeHeader(20000, decodeFrames(frames, 2, {}).seq);
    zmq::message_t parts[] = {zmq::message_t(peer.data(), peer.size()), zmq::message_t(),
                              zmq::message_t(bye.data(), bye.size())};
    router.send(parts[0], zmq::send_flags::sndmore);
    router.send(parts[1], zmq::send_flags::sndmore);
    router.send(parts[2], zmq::send_flags::none);
    receiveFrames(router, frames, 10s);
    return decodeFrames(frames, 2, {});
  });
  RemoteParticipant fluid("fake", endpoint, Role::Fluid);
  fluid.handshake();
  EXPECT_EQ(fluid.shutdown(), Json::object());
  const Message error = fake.get();
  expectRefusal(error, errc::kBadMessage, std::nullopt);  // its seq cannot be read either
  EXPECT_NE(error.fields.at("message").get<std::string>().find("header nesting depth exceeds 32"), std::string::npos)
      << error.fields.dump();
}

// ---------------------------------------------------------------------------------------------------------------
// Refusals to a second peer

TEST(Busy, RefusalsToASecondPeerCarryTheParticipantsSeqAndTheirReplyTo) {
  Served served(2, ServeOptions{}, test::ipcEndpoint());  // unauthenticated: the busy path alone
  RemoteParticipant fluid("spring_fluid", served.endpoint, Role::Fluid);
  fluid.handshake();  // WELCOME: seq 1
  RawCoupler intruder(served.endpoint);
  Message busy = intruder.request(make(MessageType::Ping, 41));
  expectRefusal(busy, errc::kBusy, 41);
  EXPECT_EQ(busy.seq, 2);
  intruder.sendFrames({"not json"});
  busy = *intruder.receive();
  expectRefusal(busy, errc::kBusy, std::nullopt);
  EXPECT_EQ(busy.seq, 3);
  intruder.sendFrames({"{\"seq\": 7, \"type\": \"SOLVE\"}"});  // invalid, but its seq can be read
  busy = *intruder.receive();
  expectRefusal(busy, errc::kBusy, 7);
  EXPECT_EQ(busy.seq, 4);
  fluid.beginStep(1, 0.0, 1e-3);  // the coupler is served on
  fluid.shutdown();
  EXPECT_EQ(served.join(), 0);
}

}  // namespace
}  // namespace pfsi::protocol
