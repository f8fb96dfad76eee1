// The section-polar CSV reader, and the polar's look-ups over its range.
#include <cstdint>

#include "core/polar.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = fastwake_fuzz::put("polar.csv", data, size);
  try {
    const fastwake::Polar p = fastwake::read_polar(file);
    for (double x : {-30.0, -5.0, 0.0, 0.5, 5.0, 30.0}) {
      (void)p.cd_at_cl(x / 10, 1e6);
      (void)p.cl_at_alpha(x, 1e6);
    }
  } catch (const fastwake::PolarError&) {
  }
  return 0;
}
