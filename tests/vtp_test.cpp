// The .vtp reader (core/vtp_reader.hpp) on what the writer (core/writers.hpp) makes: a flat
// plate's mesh and cell fields back bit for bit from the appended binary form and to the 10
// written digits from ASCII; and files cut short or altered refused with the file and the cause.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/generators.hpp"
#include "core/vtp_reader.hpp"
#include "core/writers.hpp"

namespace fastwake {
namespace {

struct Written {
  Mesh mesh;
  CellField g{"G", {}}, v{"velocity", {}};
};

Written plate() {
  FlatPlateParams p;
  p.span = 3;
  p.alpha_deg = 7;
  Written w;
  w.mesh = make_flat_plate(p, "wing", "wing").mesh;
  w.mesh.panels(3, 5) = w.mesh.panels(2, 5);  // one triangle: 3 nodes in the file
  const Eigen::Index n = w.mesh.panels.cols();
  w.g.values = Eigen::MatrixXd(1, n);
  w.v.values = Eigen::MatrixXd(3, n);
  for (Eigen::Index c = 0; c < n; ++c) {
    w.g.values(0, c) = std::sin(1.0 + c) / 3;
    w.v.values.col(c) = Vec3(c, -0.1 * c, 1e-20 * c);
  }
  w.g.values(0, 2) = std::numeric_limits<double>::quiet_NaN();  // a fault-state snapshot can hold NaN
  return w;
}

TEST(Vtp, TheWritersOutputReadsBack) {
  const Written w = plate();
  for (const VtkEncoding e : {VtkEncoding::Binary, VtkEncoding::Ascii}) {
    const bool binary = e == VtkEncoding::Binary;
    const VtpPolyData d = parse_vtp(vtp_polydata(w.mesh.nodes, w.mesh.panels, {w.g, w.v}, e), "plate.vtp", {"G", "velocity"});
    ASSERT_EQ(d.points.cols(), w.mesh.nodes.cols());
    const double tol = binary ? 0.0 : 1e-9;
    EXPECT_LE((d.points - w.mesh.nodes).cwiseAbs().maxCoeff(), tol * w.mesh.nodes.cwiseAbs().maxCoeff());
    ASSERT_EQ(d.offsets.size(), static_cast<size_t>(w.mesh.panels.cols()));
    EXPECT_EQ(d.offsets[5] - d.offsets[4], 3) << "the triangle";
    EXPECT_EQ(d.connectivity.size(), 4 * d.offsets.size() - 1);
    EXPECT_EQ(d.connectivity[static_cast<size_t>(d.offsets[4])], w.mesh.panels(0, 5));
    const Eigen::MatrixXd& g = d.cells.at("G");
    EXPECT_TRUE(std::isnan(g(0, 2)));
    for (Eigen::Index c = 0; c < g.cols(); ++c) {
      if (c != 2) {
        EXPECT_NEAR(g(0, c), w.g.values(0, c), tol * std::abs(w.g.values(0, c))) << c;
      }
    }
    const Eigen::MatrixXd& v = d.cells.at("velocity");
    ASSERT_EQ(v.rows(), 3);
    EXPECT_LE((v - w.v.values).cwiseAbs().maxCoeff(), tol * w.v.values.cwiseAbs().maxCoeff());
    if (binary) {
      EXPECT_EQ(v(2, 7), 7e-20) << "bits, not digits";
    }
  }
}

// Found by fuzz_vtp: the ASCII form's 10 digits round the largest double up past it
// ("-1.797693135e+308"), which the reader refused as not a number; it reads as an infinity (as
// strtod would), a number rounded below the smallest double as 0.
TEST(Vtp, AsciiNumbersBeyondTheDoublesReadAsInfinityOrZero) {
  Written w = plate();
  const double big = std::numeric_limits<double>::max(), tiny = std::numeric_limits<double>::denorm_min();
  w.mesh.nodes(0, 0) = -big;
  w.mesh.nodes(1, 0) = big;
  w.g.values(0, 0) = tiny;
  const VtpPolyData d = parse_vtp(vtp_polydata(w.mesh.nodes, w.mesh.panels, {w.g}, VtkEncoding::Ascii), "big.vtp", {"G"});
  EXPECT_EQ(d.points(0, 0), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(d.points(1, 0), std::numeric_limits<double>::infinity());
  EXPECT_LE(std::abs(d.cells.at("G")(0, 0)), tiny);
  // The binary form keeps them.
  const VtpPolyData b = parse_vtp(vtp_polydata(w.mesh.nodes, w.mesh.panels, {w.g}, VtkEncoding::Binary), "big.vtp", {"G"});
  EXPECT_EQ(b.points(0, 0), -big);
  EXPECT_EQ(b.cells.at("G")(0, 0), tiny);
}

TEST(Vtp, BrokenFilesAreRefusedWithTheFileAndTheCause) {
  const Written w = plate();
  const std::string bin = vtp_polydata(w.mesh.nodes, w.mesh.panels, {w.g}, VtkEncoding::Binary);
  const std::string asc = vtp_polydata(w.mesh.nodes, w.mesh.panels, {w.g}, VtkEncoding::Ascii);
  auto refused = [](const std::string& xml, const std::string& expected) {
    try {
      parse_vtp(xml, "bad.vtp", {"G"});
      ADD_FAILURE() << "accepted; expected: " << expected;
    } catch (const VtpError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.vtp: " + expected), std::string::npos) << e.what();
    }
  };
  auto replaced = [](std::string s, const std::string& from, const std::string& to) {
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  refused(bin.substr(0, bin.size() - 100), "array 'G': appended data cut short");
  refused(bin.substr(0, bin.find('_', bin.find("<AppendedData")) + 3), "the points: appended data cut short");
  refused(replaced(bin, "offset=\"0\"", "offset=\"18446744073709551615\""), "the points: appended data cut short");
  refused(replaced(bin, "offset=\"0\"", "offset=\"x\""), "expected a whole number for the offset of the points, got 'x'");
  refused(replaced(bin, "type=\"Float64\" NumberOfComponents=\"3\"", "type=\"Float32\" NumberOfComponents=\"3\""),
          "the points has type 'Float32'");
  refused(replaced(bin, "Name=\"G\"", "Name=\"H\""), "no DataArray 'G'");
  const std::string conn = "Name=\"connectivity\" format=\"ascii\">\n" + std::to_string(w.mesh.panels(0, 0)) + " ";
  refused(replaced(asc, conn, replaced(conn, std::to_string(w.mesh.panels(0, 0)) + " ", "999 ")), "the connectivity refers to point 999");
  refused(replaced(asc, "</DataArray>\n</Polys>", "4.5\n</DataArray>\n</Polys>"), "array 'offsets' holds 4.5");
  refused(replaced(asc, conn, replaced(conn, std::to_string(w.mesh.panels(0, 0)) + " ", "three ")),
          "array 'connectivity': 'three' is not a number");
  refused("", "no DataArray of Points");
}

}  // namespace
}  // namespace fastwake
