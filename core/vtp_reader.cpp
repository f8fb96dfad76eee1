#include "core/vtp_reader.hpp"

#include <charconv>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

namespace fastwake {
namespace {

// The value of attribute `name` in `tag` (empty when absent).
std::string attribute(const std::string& tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const size_t at = tag.find(key);
  if (at == std::string::npos) return {};
  const size_t begin = at + key.size(), end = tag.find('"', begin);
  return end == std::string::npos ? std::string() : tag.substr(begin, end - begin);
}

struct Reader {
  const std::string& xml;
  const std::string& file;

  [[noreturn]] void fail(const std::string& what) const { throw VtpError(file + ": " + what); }

  size_t number(const std::string& text, const std::string& what) const {
    size_t v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || ec != std::errc() || end != text.data() + text.size())
      fail("expected a whole number for " + what + ", got '" + text + "'");
    return v;
  }

  // The opening tag of the DataArray named `name`, or of the first DataArray after <Points>.
  std::string tag_of(const std::string& name, size_t& tag_end) const {
    size_t at = name.empty() ? xml.find("<Points>") : xml.find(" Name=\"" + name + "\"");
    if (at != std::string::npos && name.empty()) at = xml.find("<DataArray", at);
    tag_end = at == std::string::npos ? at : xml.find('>', at);
    const size_t tag_begin = tag_end == std::string::npos ? tag_end : xml.rfind("<DataArray", tag_end);
    if (tag_begin == std::string::npos) fail("no DataArray " + (name.empty() ? std::string("of Points") : "'" + name + "'"));
    return xml.substr(tag_begin, tag_end - tag_begin);
  }

  // The values of one DataArray, as doubles (integer types are exact up to 2^53).
  std::vector<double> values(const std::string& name, size_t& components) const {
    size_t tag_end = 0;
    const std::string tag = tag_of(name, tag_end);
    const std::string label = name.empty() ? "the points" : "array '" + name + "'";
    const std::string nc = attribute(tag, "NumberOfComponents");
    components = nc.empty() ? 1 : number(nc, "NumberOfComponents of " + label);
    if (components < 1 || components > 9) fail(label + " has " + std::to_string(components) + " components, expected 1 to 9");
    const std::string type = attribute(tag, "type");
    size_t width = 0;
    if (type == "Float64" || type == "Int64") width = 8;
    else if (type == "Int32") width = 4;
    else fail(label + " has type '" + type + "', expected Float64, Int64 or Int32");
    std::vector<double> v;
    const std::string format = attribute(tag, "format");
    if (format == "appended") {
      const size_t offset = number(attribute(tag, "offset"), "the offset of " + label);
      const size_t appended = xml.find("<AppendedData");
      const size_t data = appended == std::string::npos ? appended : xml.find('_', appended);
      if (data == std::string::npos) fail(label + " is appended but the file has no <AppendedData _");
      const size_t block = data + 1;
      if (offset > xml.size() - block || xml.size() - block - offset < sizeof(uint64_t)) fail(label + ": appended data cut short");
      uint64_t bytes = 0;
      std::memcpy(&bytes, xml.data() + block + offset, sizeof bytes);
      const size_t start = block + offset + sizeof bytes;
      if (bytes > xml.size() - start || bytes % width != 0) fail(label + ": appended data cut short");
      v.resize(static_cast<size_t>(bytes / width));
      for (size_t k = 0; k < v.size(); ++k) {
        const char* p = xml.data() + start + width * k;
        if (type == "Float64") std::memcpy(&v[k], p, 8);
        else if (type == "Int64") {
          int64_t i = 0;
          std::memcpy(&i, p, 8);
          v[k] = static_cast<double>(i);
        } else {
          int32_t i = 0;
          std::memcpy(&i, p, 4);
          v[k] = static_cast<double>(i);
        }
      }
    } else if (format == "ascii") {
      const size_t end = xml.find("</DataArray>", tag_end);
      if (end == std::string::npos) fail(label + " has no </DataArray>");
      const std::string text = xml.substr(tag_end + 1, end - tag_end - 1);
      const char *p = text.data(), *stop_at = text.data() + text.size();
      while (true) {
        while (p < stop_at && (*p == ' ' || *p == '\n' || *p == '\t' || *p == '\r')) ++p;
        if (p == stop_at) break;
        double x = 0;
        // Locale-free, and nan and inf too, as the writer prints them.
        auto [next, ec] = std::from_chars(p, stop_at, x);
        if (ec == std::errc::result_out_of_range) {
          // Beyond the doubles: the 10 digits of the ASCII form round ±1.7976931348623157e308 up
          // past the largest double (an infinity then, as strtod gives), or a tiny number down to 0.
          const std::string token(p, next);
          const size_t e = token.find_first_of("eE");
          const bool tiny = e != std::string::npos && e + 1 < token.size() && token[e + 1] == '-';
          const double magnitude = tiny ? 0.0 : std::numeric_limits<double>::infinity();
          x = token[0] == '-' ? -magnitude : magnitude;
          ec = std::errc();
        }
        if (ec != std::errc() || (next < stop_at && !std::strchr(" \n\t\r", *next))) {
          const char* stop = p;
          while (stop < stop_at && !std::strchr(" \n\t\r", *stop)) ++stop;
          fail(label + ": '" + std::string(p, stop) + "' is not a number");
        }
        v.push_back(x);
        p = next;
      }
    } else {
      fail(label + " has format '" + format + "', expected appended or ascii");
    }
    if (v.size() % components != 0)
      fail(label + " has " + std::to_string(v.size()) + " values, not a whole number of " + std::to_string(components) + "-tuples");
    return v;
  }

  std::vector<long> indices(const std::string& name) const {
    size_t components = 0;
    const std::vector<double> v = values(name, components);
    std::vector<long> out(v.size());
    for (size_t k = 0; k < v.size(); ++k) {
      if (!(v[k] >= 0 && v[k] < 9e15) || v[k] != static_cast<double>(static_cast<long>(v[k])))
        fail("array '" + name + "' holds " + std::to_string(v[k]) + ", expected indices");
      out[k] = static_cast<long>(v[k]);
    }
    return out;
  }
};

}  // namespace

VtpPolyData parse_vtp(const std::string& xml, const std::string& file, const std::vector<std::string>& cell_arrays) {
  const Reader r{xml, file};
  VtpPolyData d;
  size_t components = 0;
  const std::vector<double> xyz = r.values("", components);
  if (components != 3) r.fail("the points have " + std::to_string(components) + " components, expected 3");
  d.points = Eigen::Map<const Points>(xyz.data(), 3, static_cast<Eigen::Index>(xyz.size() / 3));
  d.connectivity = r.indices("connectivity");
  d.offsets = r.indices("offsets");
  long previous = 0;
  for (long o : d.offsets) {
    if (o < previous) r.fail("the offsets decrease");
    previous = o;
  }
  if (previous != static_cast<long>(d.connectivity.size()))
    r.fail("the last offset is " + std::to_string(previous) + ", the connectivity has " + std::to_string(d.connectivity.size()) +
           " entries");
  for (long n : d.connectivity)
    if (n >= d.points.cols()) r.fail("the connectivity refers to point " + std::to_string(n) + " of " + std::to_string(d.points.cols()));
  for (const std::string& name : cell_arrays) {
    const std::vector<double> v = r.values(name, components);
    if (v.size() != components * d.offsets.size())
      r.fail("array '" + name + "' has " + std::to_string(v.size() / components) + " tuples for " + std::to_string(d.offsets.size()) +
             " polygons");
    d.cells[name] = Eigen::Map<const Eigen::MatrixXd>(v.data(), static_cast<Eigen::Index>(components),
                                                      static_cast<Eigen::Index>(d.offsets.size()));
  }
  return d;
}

VtpPolyData read_vtp(const std::filesystem::path& file, const std::vector<std::string>& cell_arrays) {
  std::ifstream f(file, std::ios::binary);
  if (!f) throw VtpError(file.string() + ": cannot read");
  std::ostringstream buf;
  buf << f.rdbuf();
  return parse_vtp(buf.str(), file.string(), cell_arrays);
}

}  // namespace fastwake
