#pragma once
// Wake convection schemes (solver.convection), as one function of the velocity field so that the
// same code moves the wake in a simulation and a test field in tests/convection_test.cpp, which
// measures each scheme's order of accuracy.
#include <functional>
#include <vector>

#include "core/options.hpp"
#include "core/types.hpp"

namespace fastwake {

/// The velocity u (3×N) of the field at the points x (3×N).
using VelocityField = std::function<void(const Points& x, Points& u)>;

/// What Adams–Bashforth 2 remembers: the velocity of a point one step ago. previous[i] is the
/// column of point i's last velocity in `velocity`, or −1 where the point has none (a node shed
/// in the last step).
struct ConvectionHistory {
  Points velocity;
  std::vector<Eigen::Index> previous;
};

/// The positions of the points x after one step dt; u is the field's velocity at x (the caller has
/// evaluated it).
///   euler:               x + dt·u                                   (first order)
///   predictor-corrector: x + dt/2·(u + u_p), u_p the field at x + dt·u  (second order, Heun)
///   adams-bashforth2:    x + dt·(3/2·u − 1/2·u_prev) with the history's velocity, Euler for a
///                        point without one                          (second order)
/// `field` is called only by the predictor–corrector; `history` is read only by Adams–Bashforth 2
/// (null: no point has a history).
Points convect(Convection scheme, double dt, const Points& x, const Points& u, const VelocityField& field,
               const ConvectionHistory* history = nullptr);

}  // namespace fastwake
