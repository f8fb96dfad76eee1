#pragma once
// The estimated time left of a time march whose steps get dearer as the wake grows. The cost of a
// step is modelled as c·N^α in the wake size N, with c and α fitted to the steps so far (the
// median step costs of the last tenth of the steps and of a tenth around the middle give α; the
// last tenth gives c), and N extrapolated at the wake's recent growth per step. A constant cost per step (α = 0) underestimates a
// growing-wake run several times over: the wake at the end of a run is many times the wake in its
// middle.
#include <vector>

namespace fastwake {

class EtaModel {
 public:
  /// Records that step `step` ended `elapsed` seconds after the march started, the wake then of
  /// `size` nodes. Steps come in increasing order.
  void add(int step, double elapsed, double size);
  /// Seconds left until step `last` ends (0 before two steps are recorded or at the end).
  double remaining(int last) const;
  /// The fitted exponent α of the last estimate (0 until enough steps).
  double exponent() const;

 private:
  struct Point {
    int step;
    double elapsed, size;
  };
  std::vector<Point> points_;
};

}  // namespace fastwake
