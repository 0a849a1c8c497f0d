#pragma once
// The one project error type for user errors (bad scene, bad message), and the process exit codes of
// docs/launcher.md "Exit codes". Numerical failures are not exceptions: solvers return a status (see Status.hpp).

#include <stdexcept>
#include <string>

#include "common/ExitCodes.hpp"  // ExitCode, statusName: generated from common/exit_codes.json

namespace pfsi {


/// A user error: a scene field, a file or a message that is missing, mistyped, out of range or inconsistent.
/// `field` names the input (e.g. "fluid.bodies[0].density"), what() is the full message.
class InputError : public std::runtime_error {
 public:
  InputError(std::string field, const std::string& message)
      : std::runtime_error(field.empty() ? message : field + ": " + message), m_field(std::move(field)) {}
  const std::string& field() const { return m_field; }

 private:
  std::string m_field;
};

}  // namespace pfsi

/// Always-on check of user input: throws pfsi::InputError naming the field (deal.II AssertThrow style).
#define PFSI_CHECK(cond, field, message)                        \
  do {                                                          \
    if (!(cond)) throw ::pfsi::InputError((field), (message)); \
  } while (0)
