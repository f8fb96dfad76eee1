#pragma once
// GUAVLAM cases in FastWake: the original code's input files (a CaseControl file, one .geom file
// per body and one .wake file per lifting body; docs/guavlam.md) read, checked and written out as
// an equivalent FastWake case (case.toml and one OBJ mesh per body). Errors are InputError naming
// the file, the line and what was expected.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry.hpp"

namespace fastwake {

/// A .wake file: which trailing edge a lifting body sheds from (thesis appendix B.2, C.3).
struct GuavlamWake {
  std::filesystem::path file;
  int start = 0;                 ///< START: the step the wake starts at
  int nen = 0, nep = 0, nvs = -1;
  std::vector<int> corners, cormap, tewakei, telssi, telsni;  ///< as in the file (1-based)
  bool root = true;              ///< ROOT
};

/// A .geom file: one body, in its own (body-fixed) axes, with its rigid motion.
struct GuavlamBody {
  std::filesystem::path file;
  int np = 0, nn = 0, nvs = 0;
  Points nodes;                  ///< NODESLOC, 3×NN, body axes
  Quads panels;                  ///< LOCMAT, 0-based: aft-inboard, aft-outboard, fore-outboard, fore-inboard
  Quads neighbours;              ///< NBMAT as in the file: aft, outboard, fore, inboard; −1 trailing edge, −2 free edge
  Mat3 coordsys = Mat3::Identity();
  Vec3 origin = Vec3::Zero(), velocity = Vec3::Zero(), omega = Vec3::Zero(), angles = Vec3::Zero();  ///< angles in radians
  bool bluff = false;
  std::optional<double> core;
  int group = 0;
  int slow = 0;
  std::optional<GuavlamWake> wake;
  std::vector<int> trailing_edge_panels;  ///< 0-based, the panels whose aft neighbour is −1
};

struct GuavlamCase {
  std::filesystem::path file;
  int zones = 0, groups = 0, final_step = 0, start_step = 0;
  double dt = 0, core = 0;
  Vec3 freestream = Vec3::Zero();
  std::string name;
  std::vector<GuavlamBody> bodies;
  /// FastWake's simulation.steps: GUAVLAM runs the states start … final inclusive, FastWake states 0 … steps.
  int steps() const { return final_step - start_step; }
};

/// Reads and checks a GUAVLAM case: the CaseControl file, then its .geom files and their .wake
/// files (relative names are relative to the CaseControl's folder, where GUAVLAM runs).
GuavlamCase read_guavlam(const std::filesystem::path& case_control);

/// The equivalent FastWake case: its case.toml text, and each body's OBJ file (name, text).
struct FastWakeImport {
  std::string toml;
  std::vector<std::pair<std::string, std::string>> meshes;
  std::vector<std::string> notes;  ///< what the import could not carry over exactly (printed, and in the TOML)
};
FastWakeImport to_fastwake(const GuavlamCase& g);

/// read_guavlam + to_fastwake, written into `out_dir` (case.toml and the meshes) only once the
/// written case reads back as a valid FastWake case: a refused import leaves nothing behind.
/// Returns the case file written.
std::filesystem::path import_guavlam(const std::filesystem::path& case_control, const std::filesystem::path& out_dir,
                                     std::vector<std::string>* notes = nullptr);

}  // namespace fastwake
