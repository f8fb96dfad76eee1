#pragma once
// The `fastwake` command line (the contract of docs/cli.md). Returns the process exit code:
// 0 success, 2 bad input, 3 non-finite/diverged simulation, 1 anything else.
namespace fastwake {
int fastwake_main(int argc, char** argv);
}
