// The GUAVLAM reader: the input is a .geom file, read through a fixed CaseControl and, when it
// names one, a fixed .wake file (the plate's of cases/guavlam, FASTWAKE_FUZZ_WAKE); an accepted
// case is converted to FastWake's TOML and meshes.
#include <cstdint>
#include <fstream>
#include <sstream>

#include "core/case.hpp"
#include "core/guavlam.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool once = [] {
    fastwake_fuzz::put("CaseControl", "1\n2\n1\n3\n0\n0.25\n0.01\n1.0\n0.0\n0.0\nfuzz\nbody.geom\n");
    std::ifstream wake(FASTWAKE_FUZZ_WAKE);
    std::stringstream ss;
    ss << wake.rdbuf();
    fastwake_fuzz::put("plate.wake", ss.str());
    return true;
  }();
  (void)once;
  fastwake_fuzz::put("body.geom", data, size);
  try {
    (void)fastwake::to_fastwake(fastwake::read_guavlam(fastwake_fuzz::scratch() / "CaseControl"));
  } catch (const fastwake::InputError&) {
  }
  return 0;
}
