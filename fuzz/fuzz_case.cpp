// The case reader with --set overrides: the input's leading lines "--set key=value" are overrides,
// the rest is the case file. An accepted case is also described (as `check` prints it) and its
// surfaces are generated and checked under a 256 MiB memory limit, as `check` does.
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "core/case.hpp"
#include "fuzz_input.hpp"
#include "solvers/configuration.hpp"
#include "solvers/resources.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::istringstream in(text);
  std::vector<std::string> sets;
  std::string line, rest;
  std::streampos body = 0;
  while (std::getline(in, line) && line.rfind("--set ", 0) == 0) {
    sets.push_back(line.substr(6));
    body = in.tellg();
  }
  const size_t start = body < 0 ? size : static_cast<size_t>(body);
  const auto file = fastwake_fuzz::put("case.toml", data + start, size - start);
  try {
    fastwake::CaseSpec c = fastwake::read_case(file, sets);
    c.max_memory = 256.0 * 1048576;
    fastwake::check_case_limits(c);
    (void)fastwake::describe_case(c);
  } catch (const fastwake::InputError&) {
  }
  return 0;
}
