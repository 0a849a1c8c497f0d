#pragma once
// Time-step control of the coupled run: halve dt on a failed step, regrow it after success, stop below dt_min;
// and the output schedule.

#include <string>
#include <vector>

#include "coupler/CouplingSettings.hpp"

namespace pfsi {
class Archive;
}

namespace pfsi::coupler {

struct DtCut {
  double time;  ///< start of the failed step (s)
  double dt;    ///< dt of the failed attempt (s)
  std::string reason;
  std::string process = "coupler";  ///< who failed: a participant's name, or the coupler (no convergence)
  double dtAfter = 0.0;             ///< dt of the retry (s)
  std::string code;                 ///< short reason: picard_/newton_/coupling_not_converged, inverted_element, ...
};

class TimeStepControl {
 public:
  TimeStepControl(const TimeSettings& time, double growth);
  double time() const { return m_time; }
  bool finished() const;
  /// dt of the next attempt: min(dt, t_end − t).
  double nextDt() const;
  /// The attempt of size `dt` was accepted: t ← t + dt; dt ← min(growth·dt, dt_max).
  void accept(double dt);
  /// The attempt failed: record the cut and halve dt. Returns false when the new dt is below dt_min.
  /// `process` failed (default: the coupler itself), `code` is the short reason (default: `reason`).
  bool reject(double dt, const std::string& reason, const std::string& process = "coupler",
              const std::string& code = "");
  const std::vector<DtCut>& cuts() const { return m_cuts; }
  /// Whether the state reached at time t (just accepted) is due for output: t >= next output time (less a
  /// round-off margin) or t = t_end. Advances the schedule when true.
  bool outputDue();
  /// The time to label the output outputDue() announced: the scheduled time k * output_interval (or t_end) when t
  /// is within the round-off margin of it, else t; never the sum of steps with its round-off (0.05000000000000004).
  double outputTime() const { return m_outputTime; }
  /// Restart (docs/restart.md): save or load t, dt, the output schedule and the cuts so far.
  void archive(Archive& a);

 private:
  /// Times closer than this are the same (a fraction of the current step: the round-off of summed steps).
  double tolerance() const;
  TimeSettings m_settings;
  double m_growth;
  double m_time = 0.0;
  double m_dt;
  long long m_nextOutput = 1;  ///< k of the next scheduled output, at outputTime(k, output_interval)
  double m_outputTime = 0.0;
  std::vector<DtCut> m_cuts;
};

}  // namespace pfsi::coupler
