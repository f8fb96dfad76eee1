#pragma once
// Fixture of the layer check's self-test (tests/layers.cmake): core/ including from solvers/ must fail.
#include "solvers/run.hpp"
