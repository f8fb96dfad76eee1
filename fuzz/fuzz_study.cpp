// The study reader: the input is a study file beside a fixed base case (base.toml, a small steady
// wing, which the seeds name in study.case). read_study validates every member's case; an
// accepted study is also described, as `fastwake check STUDY.toml` prints it.
#include <cstdint>

#include "core/case.hpp"
#include "fuzz_input.hpp"
#include "solvers/study.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const auto base = fastwake_fuzz::put("base.toml",
                                              "[simulation]\ntype = \"steady\"\n[freestream]\nvelocity = [1, 0, 0]\n"
                                              "[[surface]]\nname = \"wing\"\nspan = 8\nchord = 1\nalpha_deg = 5\n");
  (void)base;
  const auto file = fastwake_fuzz::put("study.toml", data, size);
  try {
    // Every member under a 256 MiB limit, as fuzz_case's cases (the machine's memory otherwise).
    const fastwake::StudySpec s = fastwake::read_study(file, {"simulation.max_memory=\"256 MiB\""});
    (void)fastwake::describe_study(s);
  } catch (const fastwake::InputError&) {
  }
  return 0;
}
