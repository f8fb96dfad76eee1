#include "core/writers.hpp"

#include <bit>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace fastwake {

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  const std::filesystem::path tmp = path.string() + ".partial";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << content;
    out.flush();
    if (!out) throw std::runtime_error("error while writing " + tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
}

namespace {

// The cells' connectivity and offsets, a triangle's repeated node dropped.
void cell_lists(const Quads& cells, std::vector<int64_t>& connectivity, std::vector<int64_t>& offsets) {
  int64_t off = 0;
  for (Eigen::Index c = 0; c < cells.cols(); ++c) {
    const int n = cells(3, c) == cells(2, c) ? 3 : 4;
    for (int k = 0; k < n; ++k) connectivity.push_back(cells(k, c));
    off += n;
    offsets.push_back(off);
  }
}

std::string ascii_polydata(const Points& nodes, const Quads& cells, const std::vector<CellField>& cell_data) {
  std::ostringstream os;
  os << std::setprecision(10);
  os << "<?xml version=\"1.0\"?>\n"
     << "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n"
     << "<Piece NumberOfPoints=\"" << nodes.cols() << "\" NumberOfPolys=\"" << cells.cols() << "\">\n";
  os << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (Eigen::Index i = 0; i < nodes.cols(); ++i) os << nodes(0, i) << ' ' << nodes(1, i) << ' ' << nodes(2, i) << '\n';
  os << "</DataArray></Points>\n<Polys>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  std::vector<int64_t> connectivity, offsets;
  cell_lists(cells, connectivity, offsets);
  size_t k = 0;
  for (size_t c = 0; c < offsets.size(); ++c) {
    for (; k < static_cast<size_t>(offsets[c]); ++k) os << connectivity[k] << ' ';
    os << '\n';
  }
  os << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (int64_t o : offsets) os << o << '\n';
  os << "</DataArray>\n</Polys>\n<CellData>\n";
  for (const CellField& f : cell_data) {
    os << "<DataArray type=\"Float64\" Name=\"" << f.name << "\" NumberOfComponents=\"" << f.values.rows()
       << "\" format=\"ascii\">\n";
    for (Eigen::Index c = 0; c < f.values.cols(); ++c) {
      for (Eigen::Index r = 0; r < f.values.rows(); ++r) os << f.values(r, c) << ' ';
      os << '\n';
    }
    os << "</DataArray>\n";
  }
  os << "</CellData>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  return os.str();
}

// The appended-raw form: the XML names each array's offset into the block after <AppendedData>'s
// '_', where it sits as a UInt64 byte count followed by its little-endian values.
std::string binary_polydata(const Points& nodes, const Quads& cells, const std::vector<CellField>& cell_data) {
  static_assert(std::endian::native == std::endian::little, "the appended VTK data are written as the machine's bytes");
  std::string data;
  auto append = [&data](const void* p, size_t bytes) {
    const uint64_t n = bytes;
    const size_t at = data.size();
    data.append(reinterpret_cast<const char*>(&n), sizeof n);
    data.append(static_cast<const char*>(p), bytes);
    return at;
  };
  std::ostringstream os;
  os << "<?xml version=\"1.0\"?>\n"
     << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n"
     << "<Piece NumberOfPoints=\"" << nodes.cols() << "\" NumberOfPolys=\"" << cells.cols() << "\">\n";
  const Eigen::MatrixXd xyz = nodes;  // 3 × N column-major: x, y, z of each point in turn
  os << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\""
     << append(xyz.data(), sizeof(double) * static_cast<size_t>(xyz.size())) << "\"/></Points>\n";
  std::vector<int64_t> connectivity, offsets;
  cell_lists(cells, connectivity, offsets);
  // Int32 indices while they fit (half the bytes of Int64), as VTK reads either.
  const bool narrow = connectivity.size() < (size_t{1} << 31) && nodes.cols() < (Eigen::Index{1} << 31);
  auto indices = [&](const char* name, const std::vector<int64_t>& v) {
    size_t at;
    if (narrow) {
      const std::vector<int32_t> w(v.begin(), v.end());
      at = append(w.data(), sizeof(int32_t) * w.size());
    } else {
      at = append(v.data(), sizeof(int64_t) * v.size());
    }
    os << "<DataArray type=\"" << (narrow ? "Int32" : "Int64") << "\" Name=\"" << name << "\" format=\"appended\" offset=\"" << at
       << "\"/>\n";
  };
  os << "<Polys>\n";
  indices("connectivity", connectivity);
  indices("offsets", offsets);
  os << "</Polys>\n<CellData>\n";
  for (const CellField& f : cell_data) {
    const Eigen::MatrixXd v = f.values;  // components × cells, column-major: cell after cell
    os << "<DataArray type=\"Float64\" Name=\"" << f.name << "\" NumberOfComponents=\"" << f.values.rows()
       << "\" format=\"appended\" offset=\"" << append(v.data(), sizeof(double) * static_cast<size_t>(v.size())) << "\"/>\n";
  }
  os << "</CellData>\n</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_";
  std::string out = os.str();
  out += data;
  out += "\n</AppendedData>\n</VTKFile>\n";
  return out;
}

}  // namespace

std::string vtp_polydata(const Points& nodes, const Quads& cells, const std::vector<CellField>& cell_data,
                         VtkEncoding encoding) {
  return encoding == VtkEncoding::Ascii ? ascii_polydata(nodes, cells, cell_data) : binary_polydata(nodes, cells, cell_data);
}

namespace {

std::vector<std::string> tecplot_variables(const std::vector<CellField>& fields) {
  std::vector<std::string> v{"X", "Y", "Z"};
  for (const CellField& f : fields) {
    if (f.values.rows() == 1) v.push_back(f.name);
    else
      for (Eigen::Index r = 0; r < f.values.rows(); ++r) {
        std::ostringstream name;
        name << f.name << '_';
        if (f.values.rows() == 3) name << "xyz"[r];
        else name << r;
        v.push_back(name.str());
      }
  }
  return v;
}

}  // namespace

std::string tecplot_header(const std::string& title, const std::vector<CellField>& fields) {
  std::ostringstream os;
  os << "TITLE = \"" << title << "\"\nVARIABLES =";
  for (const std::string& v : tecplot_variables(fields)) os << " \"" << v << "\"";
  os << "\n";
  return os.str();
}

std::string tecplot_zone(const std::string& title, const Points& nodes, const Quads& cells,
                         const std::vector<CellField>& fields, double time, int strand) {
  std::ostringstream os;
  os << std::setprecision(12);
  const size_t vars = tecplot_variables(fields).size();
  os << "ZONE T=\"" << title << "\", N=" << nodes.cols() << ", E=" << cells.cols()
     << ", DATAPACKING=BLOCK, ZONETYPE=FEQUADRILATERAL";
  if (vars > 3) {
    os << ", VARLOCATION=([4";
    if (vars > 4) os << '-' << vars;
    os << "]=CELLCENTERED)";
  }
  os << ", SOLUTIONTIME=" << time << ", STRANDID=" << strand << "\n";
  // BLOCK: all values of one variable, then the next; a few numbers per line.
  auto block = [&os](auto value, Eigen::Index count) {
    for (Eigen::Index i = 0; i < count; ++i) os << value(i) << ((i + 1) % 6 == 0 || i + 1 == count ? '\n' : ' ');
  };
  for (int k = 0; k < 3; ++k) block([&](Eigen::Index i) { return nodes(k, i); }, nodes.cols());
  for (const CellField& f : fields)
    for (Eigen::Index r = 0; r < f.values.rows(); ++r) block([&](Eigen::Index c) { return f.values(r, c); }, f.values.cols());
  for (Eigen::Index c = 0; c < cells.cols(); ++c)
    os << cells(0, c) + 1 << ' ' << cells(1, c) + 1 << ' ' << cells(2, c) + 1 << ' ' << cells(3, c) + 1 << '\n';
  return os.str();
}

std::string pvd_collection(const std::vector<PvdEntry>& entries) {
  std::ostringstream os;
  os << std::setprecision(12);
  os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& e : entries)
    os << "<DataSet timestep=\"" << e.time << "\" part=\"" << e.part << "\" file=\"" << e.file << "\"/>\n";
  os << "</Collection>\n</VTKFile>\n";
  return os.str();
}

std::string csv_number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

void CsvTable::add_row(const std::vector<double>& values) {
  if (values.size() != header_.size()) throw std::logic_error("CsvTable: row width does not match the header");
  std::string row;
  for (size_t i = 0; i < values.size(); ++i) {
    if (i) row += ',';
    row += csv_number(values[i]);
  }
  rows_.push_back(std::move(row));
}

void CsvTable::add_row(const std::string& first, const std::vector<double>& rest) {
  if (rest.size() + 1 != header_.size()) throw std::logic_error("CsvTable: row width does not match the header");
  std::string row = first;
  for (double v : rest) {
    row += ',';
    row += csv_number(v);
  }
  rows_.push_back(std::move(row));
}

std::string CsvTable::str() const {
  std::string s;
  for (size_t i = 0; i < header_.size(); ++i) {
    if (i) s += ',';
    s += header_[i];
  }
  s += '\n';
  for (const auto& r : rows_) s += r + '\n';
  return s;
}

}  // namespace fastwake
