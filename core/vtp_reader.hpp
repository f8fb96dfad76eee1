#pragma once
// The reader of the .vtp files FastWake writes (core/writers.hpp, output.vtk_format "binary" or
// "ascii"): the points, the polygons and the named cell arrays, back as FastWake holds them. It
// reads what vtp_polydata() writes (one Piece, Float64 points and cell data, Int32 or Int64
// connectivity and offsets, appended raw data with UInt64 headers, or ASCII), not VTK files in
// general. The benchmarks read real wakes through it; the writers' round trip is tested and fuzzed.
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace fastwake {

/// A .vtp file that is not one FastWake wrote, or is cut short; the message names the file.
class VtpError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct VtpPolyData {
  Points points;                                  ///< 3 × N
  std::vector<long> connectivity;                 ///< the polygons' nodes, one after the other
  std::vector<long> offsets;                      ///< the end of each polygon in connectivity
  std::map<std::string, Eigen::MatrixXd> cells;   ///< the cell arrays read: components × polygons
};

/// Parses `xml` (the file's whole content; `file` names it in messages), with the cell arrays
/// named in `cell_arrays`. Checks that the arrays agree: whole points, offsets increasing to the
/// connectivity's end, connectivity within the points, one value (or tuple) per polygon.
VtpPolyData parse_vtp(const std::string& xml, const std::string& file, const std::vector<std::string>& cell_arrays);

/// Reads and parses `file`.
VtpPolyData read_vtp(const std::filesystem::path& file, const std::vector<std::string>& cell_arrays);

}  // namespace fastwake
