#pragma once
// Checkpoints of an unsteady run (output.checkpoint_every, `fastwake run --restart DIR`;
// docs/cli.md, "Checkpoint and restart"): the complete state a run needs to go on as if it had never
// stopped, as named arrays of doubles and integers and named strings, in one HDF5 file.
//
// The file is self-describing: one dataset per entry (its shape as written, 1 or 2 dimensions),
// and on the root the attributes `format` ("fastwake-checkpoint"), `version`, `step` and
// `checksum`, a 64-bit FNV-1a hash over every entry's name, kind, shape and bytes in name order.
// write() writes <file>.partial, flushes and closes it, then renames it over <file>, so the file
// in place is always a complete checkpoint; read() recomputes the checksum and refuses a file whose
// entries do not match it.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace fastwake {

class Checkpoint {
 public:
  int step = -1;  ///< the last step the state belongs to

  void put(const std::string& name, const std::vector<double>& values, long rows = -1);
  void put(const std::string& name, const Eigen::MatrixXd& m);
  void put(const std::string& name, const Eigen::VectorXd& v);
  void put_ints(const std::string& name, const std::vector<long>& values);
  void put(const std::string& name, double value) { put(name, std::vector<double>{value}); }
  void put_int(const std::string& name, long value) { put_ints(name, {value}); }
  void put_string(const std::string& name, const std::string& text);
  /// A list of one-line strings (file names, CSV rows), stored as one string of lines.
  void put_strings(const std::string& name, const std::vector<std::string>& lines);

  bool has(const std::string& name) const;
  /// The entry's values; throws std::runtime_error naming the entry when it is missing or of the
  /// other kind.
  const std::vector<double>& doubles(const std::string& name) const;
  const std::vector<long>& ints(const std::string& name) const;
  const std::string& string(const std::string& name) const;
  std::vector<std::string> strings(const std::string& name) const;
  Eigen::MatrixXd matrix(const std::string& name) const;
  Eigen::VectorXd vector(const std::string& name) const;
  double number(const std::string& name) const;
  long integer(const std::string& name) const;

  /// FNV-1a over the entries (name order), as stored in the file's `checksum` attribute.
  uint64_t checksum() const;
  /// Writes the checkpoint atomically (<file>.partial, then a rename); throws std::runtime_error.
  /// `format` is the root's format attribute: the same file layout also holds results.h5's time
  /// histories ("fastwake-results").
  void write(const std::filesystem::path& file, const std::string& format = "fastwake-checkpoint") const;
  /// Reads a checkpoint (or another file of this layout with its `format`); throws
  /// std::runtime_error naming the file and what is wrong with it (not HDF5, not of this format,
  /// another format version, a checksum that does not match).
  static Checkpoint read(const std::filesystem::path& file, const std::string& format = "fastwake-checkpoint");

  static constexpr int kVersion = 1;

 private:
  struct Entry {
    char kind = 'd';  ///< 'd' doubles, 'i' integers, 's' a string
    long rows = 0, cols = 1;
    std::vector<double> d;
    std::vector<long> i;
    std::string s;
  };
  const Entry& entry(const std::string& name, char kind) const;
  std::map<std::string, Entry> entries_;
};

/// The checkpoint file of a run's output folder.
inline std::filesystem::path checkpoint_file(const std::filesystem::path& dir) { return dir / "checkpoint.h5"; }

}  // namespace fastwake
