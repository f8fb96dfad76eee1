#include "core/allocator.hpp"
#include "solvers/cli.hpp"

int main(int argc, char** argv) {
  fastwake::keep_freed_memory();
  return fastwake::fastwake_main(argc, argv);
}
