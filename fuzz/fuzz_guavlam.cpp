// The GUAVLAM reader, one of its three files fuzzed at a time, the others the plate's of
// cases/guavlam (FASTWAKE_FUZZ_PLATE: its folder). An input starting with the line "#CaseControl"
// is the CaseControl (the rest of the input), one starting with "#wake" the .wake file; any other
// input is the .geom file. An accepted case is converted to FastWake's TOML and meshes.
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "core/case.hpp"
#include "core/guavlam.hpp"
#include "fuzz_input.hpp"

namespace {

std::string plate_file(const char* name) {
  std::ifstream in(std::string(FASTWAKE_FUZZ_PLATE) + "/" + name, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool starts_with(const uint8_t* data, size_t size, const char* prefix) {
  const size_t n = std::strlen(prefix);
  return size >= n && std::memcmp(data, prefix, n) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string control = plate_file("CaseControl"), geom = plate_file("plate.geom"), wake = plate_file("plate.wake");
  fastwake_fuzz::put("CaseControl", control);
  fastwake_fuzz::put("plate.geom", geom);
  fastwake_fuzz::put("plate.wake", wake);
  if (starts_with(data, size, "#CaseControl\n")) fastwake_fuzz::put("CaseControl", data + 13, size - 13);
  else if (starts_with(data, size, "#wake\n")) fastwake_fuzz::put("plate.wake", data + 6, size - 6);
  else fastwake_fuzz::put("plate.geom", data, size);
  try {
    (void)fastwake::to_fastwake(fastwake::read_guavlam(fastwake_fuzz::scratch() / "CaseControl"));
  } catch (const fastwake::InputError&) {
  }
  return 0;
}
