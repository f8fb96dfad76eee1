#include "solvers/progress.hpp"

#include <cstdio>
#include <string>

#include <unistd.h>

namespace fastwake {

namespace {

std::string format_eta(double s) {
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  else std::snprintf(buf, sizeof buf, "%.0f s", s);
  return buf;
}

}  // namespace

Progress::Progress(const TimeSettings& time, bool quiet, bool rotors)
    : time_(time),
      quiet_(quiet),
      rotors_(rotors),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_ - std::chrono::hours(1)) {}

void Progress::step(int n, double time, const StepCoefficients& k, int wake_nodes) {
  if (quiet_) return;
  const int steps = time_.steps;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  eta_.add(n, elapsed, wake_nodes);
  const int percent = steps > 0 ? 100 * n / steps : 100;
  const bool due = tty_ ? (now - last_print_ > std::chrono::milliseconds(250) || n == steps) : percent >= next_percent_;
  if (!due) return;
  last_print_ = now;
  next_percent_ = percent + 10;
  const double eta = eta_.remaining(steps);
  std::string line = "step " + std::to_string(n) + "/" + std::to_string(steps);
  char buf[160];
  std::snprintf(buf, sizeof buf, "  t %.4g", time);
  line += buf;
  if (time_.steps_per_rev > 0) {
    std::snprintf(buf, sizeof buf, "  rev %.2f", n / time_.steps_per_rev);
    line += buf;
  }
  for (const auto& g : k.groups)
    if (g.rotor) {
      std::snprintf(buf, sizeof buf, "  %s CT %.5f", g.name.c_str(), g.CT);
      line += buf;
    }
  if (!rotors_) {
    std::snprintf(buf, sizeof buf, "  CL %.5f", k.total.CL);
    line += buf;
  }
  line += "  wake nodes " + std::to_string(wake_nodes) + "  ETA " + format_eta(eta);
  if (tty_) std::fprintf(stderr, "\r%-110s", line.c_str());
  else std::fprintf(stderr, "%s\n", line.c_str());
  if (tty_ && n == steps) std::fprintf(stderr, "\n");
}

void Progress::interrupted() {
  if (!quiet_ && tty_) std::fprintf(stderr, "\n");
}

}  // namespace fastwake
