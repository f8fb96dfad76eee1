#include "solvers/eta.hpp"

#include <algorithm>
#include <cmath>

namespace fastwake {

void EtaModel::add(int step, double elapsed, double size) { points_.push_back({step, elapsed, size}); }

namespace {

// Mean cost per step and mean size over the recorded points (a, b] (indices into the history).
struct Window {
  double cost = 0, size = 0;
  bool ok = false;
};

}  // namespace

double EtaModel::exponent() const {
  const size_t n = points_.size();
  if (n < 9) return 0.0;
  // Two windows of the last steps: k = a tenth of the march so far, at least 4 steps.
  const size_t k = std::max<size_t>(4, (n - 1) / 10);
  if (n < 2 * k + 1) return 0.0;
  auto window = [&](size_t a, size_t b) {
    Window w;
    const double steps = points_[b].step - points_[a].step;
    if (steps <= 0) return w;
    w.cost = (points_[b].elapsed - points_[a].elapsed) / steps;
    double s = 0;
    for (size_t i = a + 1; i <= b; ++i) s += points_[i].size;
    w.size = s / static_cast<double>(b - a);
    w.ok = w.cost > 0 && w.size > 0;
    return w;
  };
  const Window recent = window(n - 1 - k, n - 1), earlier = window(n - 1 - 2 * k, n - 1 - k);
  if (!recent.ok || !earlier.ok || !(recent.size > 1.05 * earlier.size)) return 0.0;
  // Clamped: 0 (constant cost) to 2 (direct summation of the wake on itself).
  return std::clamp(std::log(recent.cost / earlier.cost) / std::log(recent.size / earlier.size), 0.0, 2.0);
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
