#pragma once
// The progress line on stderr: step, time, revolution, CT per rotor (CL without rotors), wake size
// and ETA (EtaModel: the cost of a step grows with the wake); redrawn in place on a terminal (at
// most every 250 ms), every 10 % otherwise.
#include <chrono>

#include "solvers/coefficients.hpp"
#include "solvers/configuration.hpp"
#include "solvers/eta.hpp"

namespace fastwake {

class Progress {
 public:
  Progress(const TimeSettings& time, bool quiet, bool rotors);
  void step(int n, double time, const StepCoefficients& k, int wake_nodes);
  /// The run stopped: ends the line on a terminal.
  void interrupted();

 private:
  TimeSettings time_;
  bool quiet_, rotors_, tty_;
  std::chrono::steady_clock::time_point start_, last_print_;
  int next_percent_ = 0;
  EtaModel eta_;
};

}  // namespace fastwake
