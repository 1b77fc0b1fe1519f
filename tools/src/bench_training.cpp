// PLACEHOLDER: replaced by the real 'training' benchmark within this milestone.
#include <cstdio>

#include "bench.hpp"

namespace motl::tools {

int bench_training(const BenchOptions&) {
  std::fprintf(stderr, "motl bench training: not built yet\n");
  return 2;
}

}  // namespace motl::tools
