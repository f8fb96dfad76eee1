#include "solvers/eta.hpp"

#include <algorithm>
#include <cmath>

namespace fastwake {

void EtaModel::add(int step, double elapsed, double size) { points_.push_back({step, elapsed, size}); }

double EtaModel::exponent() const {
  const size_t n = points_.size();
  if (n < 9) return 0.0;
  // Two windows of k steps (a tenth of the march so far, at least 4): the last ones, and the ones
  // around the middle of the march, where the wake was about half its size, so that the noise of
  // the step times moves α little. Their medians of the cost per step, so that an occasional dear
  // step (VTK output, the error watch) does not pass for growth.
  const size_t k = std::max<size_t>(4, (n - 1) / 10);
  if (n < 2 * k + 1) return 0.0;
  const size_t middle_end = std::max(k, std::min(n - 1 - k, (n - 1) / 2 + k / 2));
  auto window = [&](size_t a, size_t b, double& cost, double& size) {
    std::vector<double> per_step;
    size = 0;
    for (size_t i = a + 1; i <= b; ++i) {
      const double steps = points_[i].step - points_[i - 1].step;
      if (steps > 0) per_step.push_back((points_[i].elapsed - points_[i - 1].elapsed) / steps);
      size += points_[i].size;
    }
    size /= static_cast<double>(b - a);
    if (per_step.empty()) return false;
    std::nth_element(per_step.begin(), per_step.begin() + static_cast<long>(per_step.size() / 2), per_step.end());
    cost = per_step[per_step.size() / 2];
    return cost > 0 && size > 0;
  };
  double recent_cost = 0, recent_size = 0, earlier_cost = 0, earlier_size = 0;
  if (!window(n - 1 - k, n - 1, recent_cost, recent_size) || !window(middle_end - k, middle_end, earlier_cost, earlier_size) ||
      !(recent_size > 1.05 * earlier_size))
    return 0.0;
  // Clamped: 0 (constant cost) to 2 (direct summation of the wake on itself).
  return std::clamp(std::log(recent_cost / earlier_cost) / std::log(recent_size / earlier_size), 0.0, 2.0);
}

double EtaModel::remaining(int last) const {
  const size_t n = points_.size();
  if (n < 2) return 0.0;
  const Point& now = points_.back();
  if (now.step >= last) return 0.0;
  const size_t k = std::min(n - 1, std::max<size_t>(4, (n - 1) / 10));
  const Point& then = points_[n - 1 - k];
  const double steps = now.step - then.step;
  if (steps <= 0) return 0.0;
  const double cost = (now.elapsed - then.elapsed) / steps;  // per step, at about the recent size
  double mean_size = 0;
  for (size_t i = n - k; i < n; ++i) mean_size += points_[i].size;
  mean_size /= static_cast<double>(k);
  const double growth = (now.size - then.size) / steps;  // nodes per step
  const double alpha = exponent();
  if (!(mean_size > 0) || alpha == 0.0) return cost * (last - now.step);
  double total = 0;
  for (int s = 1; s <= last - now.step; ++s) total += cost * std::pow((now.size + growth * s) / mean_size, alpha);
  return total;
}

}  // namespace fastwake
