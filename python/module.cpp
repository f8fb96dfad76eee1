// The Python module's compiled part, fastwake._core (pybind11, Debian's pybind11-dev): a case run
// from a file with overrides, and every velocity evaluator on numpy arrays. python/fastwake/
// wraps it (dicts as cases, loads.csv as arrays; docs/python.md).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/case.hpp"
#include "core/options.hpp"
#include "fmm/evaluator.hpp"
#include "fmm/fmm.hpp"
#include "fmm/treecode.hpp"
#include "solvers/faults.hpp"
#include "solvers/run.hpp"

namespace py = pybind11;
using namespace fastwake;

namespace {

py::dict coefficients(const AeroCoefficients& a) {
  py::dict d;
  d["CFx"] = a.body.CF.x(), d["CFy"] = a.body.CF.y(), d["CFz"] = a.body.CF.z();
  d["CMx"] = a.body.CM.x(), d["CMy"] = a.body.CM.y(), d["CMz"] = a.body.CM.z();
  d["CL"] = a.CL, d["CD"] = a.CD, d["CY"] = a.CY;
  return d;
}

py::dict groups(const std::vector<GroupCoefficients>& gs) {
  py::dict out;
  for (const GroupCoefficients& g : gs) {
    py::dict d = coefficients(g.c);
    if (g.rotor) {
      d["CT"] = g.CT, d["CQ"] = g.CQ, d["CQ_profile"] = g.CQ_profile, d["mu"] = g.mu, d["lambda_c"] = g.lambda_c;
    }
    out[py::str(g.name)] = d;
  }
  return out;
}

py::dict run(const std::string& file, const std::string& out_dir, const std::vector<std::string>& sets, bool quiet,
             int threads) {
  RunOptions o;
  o.out_dir = out_dir;
  o.quiet = quiet;
  o.threads = threads;
  RunReport r;
  {
    py::gil_scoped_release release;
    r = run_case(read_case(file, sets), o);
  }
  py::dict d;
  d["total"] = coefficients(r.total);
  d["total_average"] = coefficients(r.total_average);
  d["groups"] = groups(r.groups);
  d["groups_average"] = groups(r.groups_average);
  d["steps"] = r.steps, d["window_steps"] = r.window_steps, d["bound_panels"] = r.bound_panels;
  d["wake_nodes"] = r.wake_nodes, d["wall_time_s"] = r.wall_time_s;
  return d;
}

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// (n, 3) rows, checked.
const double* rows3(const Array& a, const char* name, py::ssize_t n = -1) {
  if (a.ndim() != 2 || a.shape(1) != 3 || (n >= 0 && a.shape(0) != n))
    throw std::invalid_argument(std::string(name) + ": expected an (n, 3) array" +
                                (n >= 0 ? " with n = " + std::to_string(n) : std::string()));
  return a.data();
}

py::tuple induced_velocity(const Array& a, const Array& b, const Array& gamma, const Array& targets,
                           const std::string& evaluator, double tolerance, const std::string& core_model,
                           double core_radius, int vatistas_n, double theta, int order, int leaf_size, double segment_split) {
  const py::ssize_t n = a.ndim() == 2 ? a.shape(0) : -1;
  const double* pa = rows3(a, "a");
  const double* pb = rows3(b, "b", n);
  if (gamma.ndim() != 1 || gamma.shape(0) != n) throw std::invalid_argument("gamma: expected an (n,) array, n = " + std::to_string(n));
  const double* pt = rows3(targets, "targets");
  const py::ssize_t m = targets.shape(0);
  const std::optional<EvaluatorKind> kind = enum_from_string<EvaluatorKind>(evaluator);
  if (!kind) throw std::invalid_argument("evaluator: expected direct, treecode, fmm or auto, got '" + evaluator + "'");
  const std::optional<CoreModel> model = core_model_from_string(core_model);
  if (!model) throw std::invalid_argument("core_model: expected none, rankine, cutoff or vatistas, got '" + core_model + "'");
  SegmentKernel kernel;
  kernel.model = *model;
  kernel.vatistas_n = vatistas_n;
  TreecodeOptions options;
  options.tolerance = tolerance;
  options.theta = theta;
  options.order = order;
  options.leaf_size = leaf_size;
  options.segment_split = segment_split;
  Segments s;
  s.resize(static_cast<size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i)
    s.set(static_cast<size_t>(i), Vec3(pa[3 * i], pa[3 * i + 1], pa[3 * i + 2]), Vec3(pb[3 * i], pb[3 * i + 1], pb[3 * i + 2]),
          gamma.data()[i], core_radius);
  Points x(3, m);
  for (py::ssize_t k = 0; k < m; ++k) x.col(k) = Vec3(pt[3 * k], pt[3 * k + 1], pt[3 * k + 2]);
  Points u;
  py::dict stats;
  {
    py::gil_scoped_release release;
    std::unique_ptr<VelocityEvaluator> e = make_evaluator(*kind, kernel, &options);
    e->induced_velocity(s, x, u);
    if (const auto* f = dynamic_cast<const FmmEvaluator*>(e.get())) {
      py::gil_scoped_acquire acquire;
      const FmmStats& st = f->last_stats();
      stats["work"] = st.work, stats["near_pairs"] = st.near_pairs, stats["m2l"] = st.m2l, stats["m2p"] = st.m2p;
      stats["order"] = f->parameters().order, stats["theta"] = f->parameters().theta, stats["seconds"] = st.total_s();
    }
  }
  Array out({m, py::ssize_t{3}});
  double* po = out.mutable_data();
  for (py::ssize_t k = 0; k < m; ++k)
    for (int c = 0; c < 3; ++c) po[3 * k + c] = u(c, k);
  return py::make_tuple(out, stats);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "FastWake's compiled core: cases and velocity evaluators (docs/python.md)";
  m.attr("version") = FASTWAKE_LIBRARY_VERSION;
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<NumericalFault>(m, "NumericalFault", PyExc_RuntimeError);
  m.def("run", &run, py::arg("file"), py::arg("out_dir"), py::arg("sets") = std::vector<std::string>{},
        py::arg("quiet") = true, py::arg("threads") = 0,
        "Runs a case file (with --set overrides) into out_dir as `fastwake run` does; returns its coefficients.");
  m.def("induced_velocity", &induced_velocity, py::arg("a"), py::arg("b"), py::arg("gamma"), py::arg("targets"),
        py::arg("evaluator") = "direct", py::arg("tolerance") = 1e-6, py::arg("core_model") = "none",
        py::arg("core_radius") = 0.0, py::arg("vatistas_n") = 2, py::arg("theta") = 0.0, py::arg("order") = -1,
        py::arg("leaf_size") = 0, py::arg("segment_split") = 0.0,
        "Velocity induced at targets (m, 3) by segments a -> b (n, 3) of circulation gamma (n,); returns (u, stats).");
}
