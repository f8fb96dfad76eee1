// The .vtp reader, two ways. Input starting with '<': the bytes are a .vtp file, which the reader
// must read or refuse with VtpError. Otherwise the bytes make a small mesh (points, quadrilateral
// and triangular cells, a scalar and a vector cell field; any doubles, NaN and infinities
// included) that is written in both encodings and read back: the appended binary form must give
// every number's bits back, the ASCII form each number to its 10 written digits (NaN as NaN).
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "core/vtp_reader.hpp"
#include "core/writers.hpp"

namespace {

struct Bytes {
  const uint8_t* p;
  size_t n;
  template <class T>
  T take() {
    T v{};
    const size_t k = n < sizeof v ? n : sizeof v;
    std::memcpy(&v, p, k);
    p += k;
    n -= k;
    return v;
  }
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool close(double written, double read) {
  if (std::isnan(written)) return std::isnan(read);
  if (std::isinf(written)) return read == written;
  if (std::isinf(read)) return std::abs(written) > 1.797693134e308;  // 10 digits round past the largest double
  return std::abs(read - written) <= 1e-9 * std::abs(written) + 1e-300;
}

void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "vtp round trip: %s\n", what);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 0 && data[0] == '<') {
    const std::string xml(reinterpret_cast<const char*>(data), size);
    for (const char* field : {"G", "normal"}) {  // a surface file has both, a wake file G only
      try {
        (void)fastwake::parse_vtp(xml, "fuzz.vtp", {field});
      } catch (const fastwake::VtpError&) {
      }
    }
    return 0;
  }
  Bytes in{data, size};
  const int nodes = 3 + in.take<uint8_t>() % 30, cells = in.take<uint8_t>() % 20;
  fastwake::Points x(3, nodes);
  for (int i = 0; i < nodes; ++i)
    for (int k = 0; k < 3; ++k) x(k, i) = in.take<double>();
  fastwake::Quads q(4, cells);
  for (int c = 0; c < cells; ++c) {
    for (int k = 0; k < 4; ++k) q(k, c) = in.take<uint8_t>() % nodes;
    if (in.take<uint8_t>() % 2) q(3, c) = q(2, c);  // a triangle
  }
  fastwake::CellField g{"G", Eigen::MatrixXd(1, cells)}, v{"v", Eigen::MatrixXd(3, cells)};
  for (int c = 0; c < cells; ++c) {
    g.values(0, c) = in.take<double>();
    for (int k = 0; k < 3; ++k) v.values(k, c) = in.take<double>();
  }
  for (const auto encoding : {fastwake::VtkEncoding::Binary, fastwake::VtkEncoding::Ascii}) {
    const bool binary = encoding == fastwake::VtkEncoding::Binary;
    const fastwake::VtpPolyData d = fastwake::parse_vtp(fastwake::vtp_polydata(x, q, {g, v}, encoding), "round-trip.vtp", {"G", "v"});
    check(d.points.cols() == nodes && static_cast<int>(d.offsets.size()) == cells, "point or cell count");
    for (int i = 0; i < nodes; ++i)
      for (int k = 0; k < 3; ++k) check(binary ? same_bits(x(k, i), d.points(k, i)) : close(x(k, i), d.points(k, i)), "a point");
    long at = 0;
    for (int c = 0; c < cells; ++c) {
      const int corners = q(3, c) == q(2, c) ? 3 : 4;
      check(d.offsets[static_cast<size_t>(c)] == at + corners, "an offset");
      for (int k = 0; k < corners; ++k) check(d.connectivity[static_cast<size_t>(at + k)] == q(k, c), "a cell's node");
      at += corners;
      const auto& G = d.cells.at("G");
      const auto& V = d.cells.at("v");
      check(binary ? same_bits(g.values(0, c), G(0, c)) : close(g.values(0, c), G(0, c)), "a scalar cell value");
      for (int k = 0; k < 3; ++k) check(binary ? same_bits(v.values(k, c), V(k, c)) : close(v.values(k, c), V(k, c)), "a vector cell value");
    }
  }
  return 0;
}
