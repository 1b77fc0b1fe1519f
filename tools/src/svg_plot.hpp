#pragma once
// A minimal line-plot writer for the evaluation's figures (AP per iteration, precision-recall
// curves) as standalone SVG: no plotting dependency, deterministic bytes.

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
  std::vector<PlotSeries> series;
};

std::string render_svg(const PlotSpec& spec);

}  // namespace motl::tools
