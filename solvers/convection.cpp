#include "solvers/convection.hpp"

namespace fastwake {

Points convect(Convection scheme, double dt, const Points& x, const Points& u, const VelocityField& field,
               const ConvectionHistory* history) {
  Points out = x;
  switch (scheme) {
    case Convection::Euler:
      out += dt * u;
      return out;
    case Convection::PredictorCorrector: {
      const Points predicted = x + dt * u;
      Points up;
      field(predicted, up);
      out += 0.5 * dt * (u + up);
      return out;
    }
    case Convection::AdamsBashforth2:
      for (Eigen::Index i = 0; i < x.cols(); ++i) {
        const Eigen::Index h = history && static_cast<size_t>(i) < history->previous.size()
                                   ? history->previous[static_cast<size_t>(i)]
                                   : -1;
        if (h >= 0) out.col(i) += dt * (1.5 * u.col(i) - 0.5 * history->velocity.col(h));
        else out.col(i) += dt * u.col(i);
      }
      return out;
  }
  return out;
}

}  // namespace fastwake
