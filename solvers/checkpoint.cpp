#include "solvers/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <hdf5.h>

namespace fastwake {

namespace {

// FNV-1a, 64 bits.
struct Fnv {
  uint64_t h = 1469598103934665603ull;
  void add(const void* p, size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 1099511628211ull;
    }
  }
  template <class T>
  void add(const T& v) {
    add(&v, sizeof v);
  }
};

/// Closes an HDF5 handle at scope exit.
struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Handle() {
    if (id >= 0) close(id);
  }
  operator hid_t() const { return id; }
};

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& what) {
  throw std::runtime_error("checkpoint " + file.string() + ": " + what);
}

void string_attribute(hid_t at, const char* name, const std::string& value) {
  Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type, value.size() + 1);
  H5Tset_strpad(type, H5T_STR_NULLTERM);
  Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  Handle a{H5Acreate2(at, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  H5Awrite(a, type, value.c_str());
}

template <class T>
void number_attribute(hid_t at, const char* name, hid_t type, T value) {
  Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  Handle a{H5Acreate2(at, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  H5Awrite(a, type, &value);
}

bool read_string_attribute(hid_t at, const char* name, std::string& out) {
  if (H5Aexists(at, name) <= 0) return false;
  Handle a{H5Aopen(at, name, H5P_DEFAULT), H5Aclose};
  Handle type{H5Aget_type(a), H5Tclose};
  if (H5Tget_class(type) != H5T_STRING) return false;
  std::vector<char> buf(H5Tget_size(type) + 1, '\0');
  Handle mem{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(mem, buf.size());
  if (H5Aread(a, mem, buf.data()) < 0) return false;
  out = buf.data();
  return true;
}

template <class T>
bool read_number_attribute(hid_t at, const char* name, hid_t type, T& out) {
  if (H5Aexists(at, name) <= 0) return false;
  Handle a{H5Aopen(at, name, H5P_DEFAULT), H5Aclose};
  return H5Aread(a, type, &out) >= 0;
}

}  // namespace

void Checkpoint::put(const std::string& name, const std::vector<double>& values, long rows) {
  Entry& e = entries_[name];
  e = Entry{};
  e.kind = 'd';
  e.d = values;
  e.rows = rows >= 0 ? rows : static_cast<long>(values.size());
  e.cols = e.rows > 0 ? static_cast<long>(values.size()) / e.rows : 1;
  if (e.rows * e.cols != static_cast<long>(values.size())) throw std::logic_error("Checkpoint::put: shape of " + name);
}

void Checkpoint::put(const std::string& name, const Eigen::MatrixXd& m) {
  // Row by row (C order, as HDF5 stores it).
  std::vector<double> v(static_cast<size_t>(m.size()));
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) v[static_cast<size_t>(r * m.cols() + c)] = m(r, c);
  put(name, v, static_cast<long>(m.rows()));
  entries_[name].cols = static_cast<long>(m.cols());
}

void Checkpoint::put(const std::string& name, const Eigen::VectorXd& v) {
  put(name, std::vector<double>(v.data(), v.data() + v.size()));
}

void Checkpoint::put_ints(const std::string& name, const std::vector<long>& values) {
  Entry& e = entries_[name];
  e = Entry{};
  e.kind = 'i';
  e.i = values;
  e.rows = static_cast<long>(values.size());
}

void Checkpoint::put_string(const std::string& name, const std::string& text) {
  Entry& e = entries_[name];
  e = Entry{};
  e.kind = 's';
  e.s = text;
  e.rows = 1;
}

void Checkpoint::put_strings(const std::string& name, const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& l : lines) {
    if (l.find('\n') != std::string::npos) throw std::logic_error("Checkpoint::put_strings: a line break in " + name);
    text += l + "\n";
  }
  put_string(name, text);
}

std::vector<std::string> Checkpoint::strings(const std::string& name) const {
  const std::string& text = string(name);
  std::vector<std::string> lines;
  for (size_t b = 0, e; b < text.size(); b = e + 1) {
    e = text.find('\n', b);
    if (e == std::string::npos) e = text.size();
    lines.push_back(text.substr(b, e - b));
  }
  return lines;
}

bool Checkpoint::has(const std::string& name) const { return entries_.count(name) > 0; }

const Checkpoint::Entry& Checkpoint::entry(const std::string& name, char kind) const {
  const auto it = entries_.find(name);
  if (it == entries_.end()) throw std::runtime_error("checkpoint: no entry '" + name + "'");
  if (it->second.kind != kind) throw std::runtime_error("checkpoint: entry '" + name + "' is of another kind");
  return it->second;
}

const std::vector<double>& Checkpoint::doubles(const std::string& name) const { return entry(name, 'd').d; }
const std::vector<long>& Checkpoint::ints(const std::string& name) const { return entry(name, 'i').i; }
const std::string& Checkpoint::string(const std::string& name) const { return entry(name, 's').s; }

Eigen::MatrixXd Checkpoint::matrix(const std::string& name) const {
  const Entry& e = entry(name, 'd');
  Eigen::MatrixXd m(e.rows, e.cols);
  for (long r = 0; r < e.rows; ++r)
    for (long c = 0; c < e.cols; ++c) m(r, c) = e.d[static_cast<size_t>(r * e.cols + c)];
  return m;
}

Eigen::VectorXd Checkpoint::vector(const std::string& name) const {
  const std::vector<double>& d = doubles(name);
  return Eigen::Map<const Eigen::VectorXd>(d.data(), static_cast<Eigen::Index>(d.size()));
}

double Checkpoint::number(const std::string& name) const {
  const std::vector<double>& d = doubles(name);
  if (d.size() != 1) throw std::runtime_error("checkpoint: entry '" + name + "' is not one number");
  return d[0];
}

long Checkpoint::integer(const std::string& name) const {
  const std::vector<long>& i = ints(name);
  if (i.size() != 1) throw std::runtime_error("checkpoint: entry '" + name + "' is not one integer");
  return i[0];
}

uint64_t Checkpoint::checksum() const {
  Fnv f;
  for (const auto& [name, e] : entries_) {
    f.add(name.data(), name.size());
    f.add(e.kind);
    f.add(static_cast<int64_t>(e.rows));
    f.add(static_cast<int64_t>(e.cols));
    if (e.kind == 'd') f.add(e.d.data(), e.d.size() * sizeof(double));
    for (long v : e.i) f.add(static_cast<int64_t>(v));
    f.add(e.s.data(), e.s.size());
  }
  f.add(static_cast<int64_t>(step));
  return f.h;
}

void Checkpoint::write(const std::filesystem::path& file, const std::string& format) const {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const std::filesystem::path partial = file.string() + ".partial";
  {
    Handle f{H5Fcreate(partial.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose};
    if (f < 0) fail(partial, "cannot create the file");
    string_attribute(f, "format", format);
    number_attribute(f, "version", H5T_NATIVE_INT, kVersion);
    number_attribute(f, "step", H5T_NATIVE_LONG, static_cast<long>(step));
    number_attribute(f, "checksum", H5T_NATIVE_UINT64, checksum());
    for (const auto& [name, e] : entries_) {
      herr_t ok = 0;
      if (e.kind == 's') {
        Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
        H5Tset_size(type, e.s.size() + 1);
        H5Tset_strpad(type, H5T_STR_NULLTERM);
        Handle space{H5Screate(H5S_SCALAR), H5Sclose};
        Handle d{H5Dcreate2(f, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose};
        ok = d < 0 ? -1 : H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, e.s.c_str());
      } else {
        const hsize_t dims[2] = {static_cast<hsize_t>(e.rows), static_cast<hsize_t>(e.cols)};
        Handle space{H5Screate_simple(e.cols == 1 ? 1 : 2, dims, nullptr), H5Sclose};
        const hid_t type = e.kind == 'd' ? H5T_NATIVE_DOUBLE : H5T_NATIVE_LONG;
        Handle d{H5Dcreate2(f, name.c_str(), e.kind == 'd' ? H5T_IEEE_F64LE : H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT,
                            H5P_DEFAULT),
                 H5Dclose};
        const void* data = e.kind == 'd' ? static_cast<const void*>(e.d.data()) : static_cast<const void*>(e.i.data());
        ok = d < 0 ? -1 : (e.rows * e.cols == 0 ? 0 : H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data));
      }
      if (ok < 0) fail(partial, "cannot write entry '" + name + "'");
    }
    if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) fail(partial, "cannot flush the file");
  }
  // On disk before it takes the checkpoint's name: a crash leaves the last complete one in place.
  const int fd = ::open(partial.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  std::error_code ec;
  std::filesystem::rename(partial, file, ec);
  if (ec) fail(file, "cannot rename " + partial.string() + " into place: " + ec.message());
}

Checkpoint Checkpoint::read(const std::filesystem::path& file, const std::string& expected) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (!std::filesystem::exists(file)) fail(file, "no such file (the run wrote no checkpoint: output.checkpoint_every)");
  if (H5Fis_hdf5(file.c_str()) <= 0) fail(file, "not an HDF5 file");
  Handle f{H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (f < 0) fail(file, "cannot open the file");
  std::string format;
  int version = 0;
  long step = -1;
  uint64_t stored = 0;
  if (!read_string_attribute(f, "format", format) || format != expected)
    fail(file, expected == "fastwake-checkpoint" ? "not a FastWake checkpoint" : "not a FastWake file of format " + expected);
  if (!read_number_attribute(f, "version", H5T_NATIVE_INT, version) || version != kVersion)
    fail(file, "format version " + std::to_string(version) + ", this FastWake reads version " + std::to_string(kVersion));
  if (!read_number_attribute(f, "step", H5T_NATIVE_LONG, step) || !read_number_attribute(f, "checksum", H5T_NATIVE_UINT64, stored))
    fail(file, "no step or checksum attribute");
  Checkpoint c;
  c.step = static_cast<int>(step);
  struct Visit {
    Checkpoint* c;
    std::string error;
  } visit{&c, ""};
  const auto each = [](hid_t group, const char* name, const H5L_info_t*, void* data) -> herr_t {
    auto* v = static_cast<Visit*>(data);
    Handle d{H5Dopen2(group, name, H5P_DEFAULT), H5Dclose};
    if (d < 0) {
      v->error = std::string("entry '") + name + "' is not a dataset";
      return -1;
    }
    Handle type{H5Dget_type(d), H5Tclose};
    Handle space{H5Dget_space(d), H5Sclose};
    const int rank = H5Sget_simple_extent_ndims(space);
    hsize_t dims[2] = {1, 1};
    if (rank > 0) H5Sget_simple_extent_dims(space, dims, nullptr);
    const H5T_class_t cls = H5Tget_class(type);
    if (cls == H5T_STRING) {
      std::vector<char> buf(H5Tget_size(type) + 1, '\0');
      Handle mem{H5Tcopy(H5T_C_S1), H5Tclose};
      H5Tset_size(mem, buf.size());
      if (H5Dread(d, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0) {
        v->error = std::string("cannot read entry '") + name + "'";
        return -1;
      }
      v->c->put_string(name, buf.data());
      return 0;
    }
    const long rows = static_cast<long>(dims[0]), cols = rank == 2 ? static_cast<long>(dims[1]) : 1;
    const auto n = static_cast<size_t>(rows * cols);
    herr_t ok = 0;
    if (cls == H5T_FLOAT) {
      std::vector<double> values(n);
      if (n > 0) ok = H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
      v->c->put(name, values, rows);
      v->c->entries_[name].cols = cols;
    } else if (cls == H5T_INTEGER) {
      std::vector<long> values(n);
      if (n > 0) ok = H5Dread(d, H5T_NATIVE_LONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
      v->c->put_ints(name, values);
    } else {
      v->error = std::string("entry '") + name + "' is of an unknown type";
      return -1;
    }
    if (ok < 0) {
      v->error = std::string("cannot read entry '") + name + "'";
      return -1;
    }
    return 0;
  };
  if (H5Literate(f, H5_INDEX_NAME, H5_ITER_INC, nullptr, each, &visit) < 0)
    fail(file, visit.error.empty() ? "cannot list its entries" : visit.error);
  if (c.checksum() != stored) fail(file, "its checksum does not match its contents (a damaged file)");
  return c;
}

}  // namespace fastwake
