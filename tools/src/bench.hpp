#pragma once
// `motl bench STAGE`: one benchmark per pipeline stage on simulated `atrium` revolutions. Each
// stage prints its figures and, where a baseline exists, the ratio and whether the results are
// identical. Stages live in bench_*.cpp.

#include <cstdint>
#include <string>

namespace motl::tools {

struct BenchOptions {
  std::string scene;        // default: the atrium scene
  std::uint64_t seed = 1;
  double seconds = 10.0;    // simulated time rendered as input
  int repetitions = 3;      // timing repetitions; medians are reported
};

int bench_clustering(const BenchOptions& options);
int bench_pipeline(const BenchOptions& options);
int bench_training(const BenchOptions& options);
int bench_legs(const BenchOptions& options);
int bench_upper_body(const BenchOptions& options);
int bench_scip(const BenchOptions& options);
int bench_tracker(const BenchOptions& options);
int bench_bag(const BenchOptions& options);

}  // namespace motl::tools
