#pragma once
// Line plots for the evaluation's figures (AP per iteration as the paper's Fig. 5,
// precision-recall curves as its Fig. 6), drawn once with cairo and written as SVG and PNG.
// The same spec gives the same bytes.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace motl::tools {

struct PlotSeries {
  std::string label;
  std::vector<std::pair<double, double>> points;  // (x, y), drawn in order
  bool markers = false;
  bool dashed = false;
};

struct PlotSpec {
  std::string title;
  std::string x_label;
  std::string y_label;
  double x_min = 0.0, x_max = 1.0, y_min = 0.0, y_max = 1.0;
  bool x_integer = false;  // ticks at whole numbers (iterations), labelled without decimals
  std::vector<PlotSeries> series;
};

// Writes `base`.svg and `base`.png (base without extension); returns the two paths. Throws
// std::runtime_error naming the file when one cannot be written.
std::vector<std::filesystem::path> write_plot(const PlotSpec& spec, const std::filesystem::path& base);

}  // namespace motl::tools
