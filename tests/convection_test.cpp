// The wake convection schemes' order of accuracy (solvers/convection.hpp, the function the
// unsteady solver moves its wake with): points advected through solid-body rotation about z,
// u = ω × x, whose exact solution is the rotation by ωt. Halving the step must halve Euler's error
// at a fixed end time (first order) and quarter the predictor–corrector's and Adams–Bashforth 2's
// (second order). A predictor–corrector whose corrector is first order (x + dt·u_p) or an AB2
// with the wrong weights fails here.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "solvers/convection.hpp"

namespace fastwake {
namespace {

constexpr double kOmega = 1.3;

void rotation(const Points& x, Points& u) {
  u.resize(3, x.cols());
  for (Eigen::Index i = 0; i < x.cols(); ++i) u.col(i) = Vec3(0, 0, kOmega).cross(Vec3(x.col(i)));
}

Points start() {
  Points x(3, 4);
  x << 1.0, 0.0, -0.7, 0.3,  //
      0.0, 2.0, 0.4, -0.5,   //
      0.0, 0.5, -1.0, 2.0;
  return x;
}

/// Largest position error at t = 1 after `steps` steps of `scheme`.
double error_after(Convection scheme, int steps) {
  const double dt = 1.0 / steps;
  Points x = start();
  ConvectionHistory history;
  for (int n = 0; n < steps; ++n) {
    Points u;
    rotation(x, u);
    const Points next = convect(scheme, dt, x, u, rotation, &history);
    history.velocity = u;  // every point has a history from the second step on
    history.previous.resize(static_cast<size_t>(x.cols()));
    for (Eigen::Index i = 0; i < x.cols(); ++i) history.previous[static_cast<size_t>(i)] = i;
    x = next;
  }
  const Eigen::Matrix3d R = Eigen::AngleAxisd(kOmega, Vec3::UnitZ()).toRotationMatrix();
  return (x - R * start()).colwise().norm().maxCoeff();
}

/// The observed order from steps n, 2n, 4n (the last two halvings' mean).
double observed_order(Convection scheme, int n) {
  const double e1 = error_after(scheme, n), e2 = error_after(scheme, 2 * n), e4 = error_after(scheme, 4 * n);
  const double p = 0.5 * (std::log2(e1 / e2) + std::log2(e2 / e4));
  std::printf("%s: errors %.3e %.3e %.3e at %d, %d, %d steps: order %.3f\n", std::string(to_string(scheme)).c_str(), e1,
              e2, e4, n, 2 * n, 4 * n, p);
  return p;
}

TEST(Convection, EulerIsFirstOrder) { EXPECT_NEAR(observed_order(Convection::Euler, 40), 1.0, 0.1); }

TEST(Convection, PredictorCorrectorIsSecondOrder) {
  EXPECT_NEAR(observed_order(Convection::PredictorCorrector, 40), 2.0, 0.1);
}

TEST(Convection, AdamsBashforth2IsSecondOrder) {
  EXPECT_NEAR(observed_order(Convection::AdamsBashforth2, 40), 2.0, 0.15);
}

TEST(Convection, AdamsBashforth2WithoutHistoryIsEuler) {
  // A point shed in the last step has no previous velocity: it takes an Euler step.
  const Points x = start();
  Points u;
  rotation(x, u);
  ConvectionHistory history;
  history.velocity = 7.0 * u;
  history.previous.assign(static_cast<size_t>(x.cols()), -1);
  const Points euler = convect(Convection::Euler, 0.1, x, u, rotation);
  EXPECT_TRUE(convect(Convection::AdamsBashforth2, 0.1, x, u, rotation, &history) == euler);
  EXPECT_TRUE(convect(Convection::AdamsBashforth2, 0.1, x, u, rotation, nullptr) == euler);
}

}  // namespace
}  // namespace fastwake
