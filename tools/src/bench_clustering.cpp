// PLACEHOLDER: replaced by the real 'clustering' benchmark within this milestone.
#include <cstdio>

#include "bench.hpp"

namespace motl::tools {

int bench_clustering(const BenchOptions&) {
  std::fprintf(stderr, "motl bench clustering: not built yet\n");
  return 2;
}

}  // namespace motl::tools
