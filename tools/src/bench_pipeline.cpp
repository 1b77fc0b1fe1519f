// PLACEHOLDER: replaced by the real 'pipeline' benchmark within this milestone.
#include <cstdio>

#include "bench.hpp"

namespace motl::tools {

int bench_pipeline(const BenchOptions&) {
  std::fprintf(stderr, "motl bench pipeline: not built yet\n");
  return 2;
}

}  // namespace motl::tools
