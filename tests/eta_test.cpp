// The progress line's time left (solvers/eta.hpp) on marches whose step cost grows with the wake
// as c·N^α: the model must find α and sum the growing costs ahead, where a constant cost per step
// is off several times (measured on the long-wake case: 5.8 min left at revolution 60 of 100 when
// 18 were left).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "solvers/eta.hpp"

namespace fastwake {
namespace {

struct March {
  double alpha, c, growth;  // step k costs c·N(k)^α with N(k) = growth·k nodes
  double cost(int k) const { return c * std::pow(growth * k, alpha); }
};

// Records steps 1 … n of the march and returns (model's time left, true time left) to step `last`.
std::pair<double, double> estimate(const March& m, int n, int last) {
  EtaModel eta;
  double t = 0;
  eta.add(0, 0.0, 0.0);
  for (int k = 1; k <= n; ++k) {
    t += m.cost(k);
    eta.add(k, t, m.growth * k);
  }
  double left = 0;
  for (int k = n + 1; k <= last; ++k) left += m.cost(k);
  return {eta.remaining(last), left};
}

TEST(Eta, FollowsACostThatGrowsLinearlyWithTheWake) {
  const March m{1.0, 1e-4, 32.0};
  const auto [model, truth] = estimate(m, 1200, 3600);
  const double constant_rate = [&] {
    double t = 0;
    for (int k = 1; k <= 1200; ++k) t += m.cost(k);
    return t / 1200 * 2400;
  }();
  EXPECT_NEAR(model / truth, 1.0, 0.05) << model << " s estimated, " << truth << " s left";
  EXPECT_LT(constant_rate / truth, 0.3) << "the constant-rate estimate this replaces";
}

TEST(Eta, FindsTheExponentOfTheCost) {
  for (double alpha : {0.0, 0.5, 1.0, 1.5, 2.0}) {
    const March m{alpha, 1e-6, 10.0};
    EtaModel eta;
    double t = 0;
    for (int k = 1; k <= 400; ++k) {
      t += m.cost(k);
      eta.add(k, t, m.growth * k);
    }
    EXPECT_NEAR(eta.exponent(), alpha, 0.05) << "alpha " << alpha;
    const auto [model, truth] = estimate(m, 400, 1000);
    EXPECT_NEAR(model / truth, 1.0, 0.1) << "alpha " << alpha << ": " << model << " s estimated, " << truth << " s left";
  }
}

TEST(Eta, OccasionalDearStepsAreNotGrowth) {
  // Every 180th step also writes VTK output (here ten steps' worth of time), and the progress line
  // is printed at exactly those steps: the estimate must not read the spike as a growing cost.
  const March m{1.0, 1e-4, 32.0};
  EtaModel eta;
  double t = 0;
  double worst = 0;
  for (int k = 1; k <= 3600; ++k) {
    const bool output = k % 180 == 0;
    t += m.cost(k) * (output ? 10.0 : 1.0);
    eta.add(k, t, m.growth * k);
    if (output && k >= 540 && k < 3600) {
      double left = 0;
      for (int j = k + 1; j <= 3600; ++j) left += m.cost(j) * (j % 180 == 0 ? 10.0 : 1.0);
      worst = std::max(worst, std::abs(eta.remaining(3600) / left - 1));
    }
  }
  EXPECT_LT(worst, 0.2) << "largest relative error of the time left, printed at the output steps";
}

TEST(Eta, NoisyStepTimesStillGiveTheTimeLeft) {
  // A shared machine: the step times run slow or fast by up to 25 % for stretches of 50–300 steps
  // (seeded). No estimate can know the load ahead, so the time left is off by about the load's
  // swing; but an exponent fitted to two neighbouring windows swings it far more over a long
  // horizon (3,600 steps): 0.83 relative at worst here, against 0.39 with the middle window.
  std::mt19937 rng(20261221u);
  std::uniform_real_distribution<double> load(0.8, 1.25);
  std::uniform_int_distribution<int> stretch(50, 300);
  const March m{1.1, 1e-5, 32.0};
  std::vector<double> cost(3601, 0.0);
  double factor = 1.0;
  for (int k = 1, next = 0; k <= 3600; ++k) {
    if (k >= next) factor = load(rng), next = k + stretch(rng);
    cost[static_cast<size_t>(k)] = m.cost(k) * factor;
  }
  EtaModel eta;
  double t = 0, worst = 0;
  eta.add(0, 0.0, 0.0);
  for (int k = 1; k < 3600; ++k) {
    t += cost[static_cast<size_t>(k)];
    eta.add(k, t, m.growth * k);
    if (k % 360 == 0 && k >= 720) {
      double left = 0;
      for (int j = k + 1; j <= 3600; ++j) left += cost[static_cast<size_t>(j)];
      worst = std::max(worst, std::abs(eta.remaining(3600) / left - 1));
    }
  }
  EXPECT_LT(worst, 0.45) << "largest relative error of the time left from 20 % of the march on";
}

TEST(Eta, ConstantWakeIsAConstantRate) {
  // A truncated wake (wake.max_rows) stops growing: the cost per step is constant again.
  EtaModel eta;
  for (int k = 0; k <= 100; ++k) eta.add(k, 0.5 * k, 5000.0);
  EXPECT_NEAR(eta.remaining(300), 100.0, 1e-9);
  EXPECT_EQ(eta.remaining(100), 0.0);
}

}  // namespace
}  // namespace fastwake
