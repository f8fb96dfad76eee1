#pragma once
// Output writers: VTK XML PolyData (.vtp) and ParaView collections (.pvd), and a whole-file
// text writer that replaces its target only once the content is complete.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/types.hpp"

namespace fastwake {

/// Writes `content` to `path` through a temporary file and a rename, so a reader never sees a
/// half-written file. Throws std::runtime_error naming the path on failure.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

struct CellField {
  std::string name;
  Eigen::MatrixXd values;  ///< components × cells (1 row: scalar, 3 rows: vector)
};

/// How a .vtp file holds its numbers: raw little-endian bytes appended after the XML (full double
/// precision, 8 bytes a number, each array preceded by its UInt64 byte count) or ASCII text (10
/// significant digits, readable in an editor).
enum class VtkEncoding { Binary, Ascii };

/// VTK XML PolyData of quadrilateral/triangular cells (a triangle's repeated node dropped).
std::string vtp_polydata(const Points& nodes, const Quads& cells, const std::vector<CellField>& cell_data,
                         VtkEncoding encoding = VtkEncoding::Binary);

/// One Tecplot ASCII zone (FEQUADRILATERAL, DATAPACKING=BLOCK, as GUAVLAM wrote its surfaces):
/// the node coordinates X, Y, Z, then every field's components as cell-centred variables, then
/// the cells' 1-based node lists (a triangle repeats its last node). `fields` must be the same
/// names and sizes in every zone of a file; tecplot_header() names them.
std::string tecplot_zone(const std::string& title, const Points& nodes, const Quads& cells,
                         const std::vector<CellField>& fields, double time, int strand);
/// The file header for zones with these fields: TITLE and VARIABLES (X, Y, Z, then each field's
/// name, or name_x, name_y, name_z for 3 components).
std::string tecplot_header(const std::string& title, const std::vector<CellField>& fields);

struct PvdEntry {
  double time = 0.0;
  int part = 0;
  std::string file;  ///< relative to the .pvd
};
/// A .pvd collection (ParaView time series; several parts per time step).
std::string pvd_collection(const std::vector<PvdEntry>& entries);

/// A number as FastWake writes it in CSV files: 12 significant digits ("%.12g").
std::string csv_number(double v);

/// CSV with a header row; numbers written with csv_number().
class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> header) : header_(std::move(header)) {}
  void add_row(const std::vector<double>& values);
  void add_row(const std::string& first, const std::vector<double>& rest);
  std::string str() const;
  size_t columns() const { return header_.size(); }
  /// The rows added so far, as written (a checkpoint keeps them), and their restoration.
  const std::vector<std::string>& rows() const { return rows_; }
  void set_rows(std::vector<std::string> rows) { rows_ = std::move(rows); }

 private:
  std::vector<std::string> header_;
  std::vector<std::string> rows_;
};

}  // namespace fastwake
