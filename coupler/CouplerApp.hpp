#pragma once
// The `coupler` executable (docs/scene.md): `coupler --scene FILE --check` and
// `coupler --scene FILE --out DIR --fluid ENDPOINT --structure ENDPOINT [--secret-file PATH]` (tcp://HOST:PORT or
// ipc:///PATH; the secret authenticates the handshake, docs/protocol.md §12).

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/CommandLine.hpp"
#include "coupler/CouplingParticipant.hpp"

namespace pfsi::coupler {

/// The options every process has (secretFile empty = none) and the participants' endpoints.
struct CouplerArguments : ProcessOptions {
  std::string fluid, structure;  ///< --fluid, --structure ENDPOINT
  RestartOptions restart;        ///< --checkpoint-every, --checkpoint-dir, --restart (docs/restart.md)
};

/// Parse the command line (without the program name); throws InputError naming the option, and
/// pfsi::CommandLineExit after printing --help or --version (common/CommandLine.hpp).
CouplerArguments parseCouplerArguments(const std::vector<std::string>& args);

/// The participant's name in messages: the scene's `<section>.solver` when it is a name, else the file name of
/// the last element of `<section>.solver.command`, else the section name.
std::string participantName(const Json& scene, const std::string& section);

/// Makes the participant reached at `endpoint`; `secret` is the key of --secret-file (pfsi::readSecretFile), empty
/// without one.
using ParticipantFactory = std::function<std::unique_ptr<CouplingParticipant>(
    const std::string& name, const std::string& endpoint, protocol::Role role, const std::string& secret)>;

/// The whole program: returns the process exit code (pfsi::ExitCode).
int runCoupler(const std::vector<std::string>& args, const ParticipantFactory& makeParticipant);

}  // namespace pfsi::coupler
