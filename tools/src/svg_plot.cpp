#include "svg_plot.hpp"

#include <cmath>
#include <cstdio>

namespace motl::tools {

namespace {

constexpr double kWidth = 640, kHeight = 440;
constexpr double kLeft = 70, kRight = 170, kTop = 40, kBottom = 60;
constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"};

std::string escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f", v);
  return buffer;
}

}  // namespace

std::string render_svg(const PlotSpec& spec) {
  const double plot_w = kWidth - kLeft - kRight, plot_h = kHeight - kTop - kBottom;
  const double x_span = spec.x_max > spec.x_min ? spec.x_max - spec.x_min : 1.0;
  const double y_span = spec.y_max > spec.y_min ? spec.y_max - spec.y_min : 1.0;
  auto sx = [&](double x) { return kLeft + (x - spec.x_min) / x_span * plot_w; };
  auto sy = [&](double y) { return kTop + plot_h - (y - spec.y_min) / y_span * plot_h; };

  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + number(kWidth) + "\" height=\"" +
                  number(kHeight) + "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  s += "<text x=\"" + number(kLeft + plot_w / 2) + "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" +
       escape(spec.title) + "</text>\n";
  // Grid and ticks: five divisions on each axis.
  for (int i = 0; i <= 5; ++i) {
    const double fx = spec.x_min + x_span * i / 5.0, fy = spec.y_min + y_span * i / 5.0;
    s += "<line x1=\"" + number(sx(fx)) + "\" y1=\"" + number(kTop) + "\" x2=\"" + number(sx(fx)) + "\" y2=\"" +
         number(kTop + plot_h) + "\" stroke=\"#ddd\"/>\n";
    s += "<line x1=\"" + number(kLeft) + "\" y1=\"" + number(sy(fy)) + "\" x2=\"" + number(kLeft + plot_w) +
         "\" y2=\"" + number(sy(fy)) + "\" stroke=\"#ddd\"/>\n";
    s += "<text x=\"" + number(sx(fx)) + "\" y=\"" + number(kTop + plot_h + 18) + "\" text-anchor=\"middle\">" +
         number(fx) + "</text>\n";
    s += "<text x=\"" + number(kLeft - 8) + "\" y=\"" + number(sy(fy) + 4) + "\" text-anchor=\"end\">" + number(fy) +
         "</text>\n";
  }
  s += "<rect x=\"" + number(kLeft) + "\" y=\"" + number(kTop) + "\" width=\"" + number(plot_w) + "\" height=\"" +
       number(plot_h) + "\" fill=\"none\" stroke=\"black\"/>\n";
  s += "<text x=\"" + number(kLeft + plot_w / 2) + "\" y=\"" + number(kHeight - 18) + "\" text-anchor=\"middle\">" +
       escape(spec.x_label) + "</text>\n";
  s += "<text transform=\"translate(18," + number(kTop + plot_h / 2) + ") rotate(-90)\" text-anchor=\"middle\">" +
       escape(spec.y_label) + "</text>\n";
  for (std::size_t i = 0; i < spec.series.size(); ++i) {
    const PlotSeries& series = spec.series[i];
    const char* colour = kColours[i % (sizeof kColours / sizeof *kColours)];
    std::string path;
    for (const auto& [x, y] : series.points) {
      path += (path.empty() ? "M" : " L") + number(sx(x)) + "," + number(sy(y));
    }
    if (!path.empty()) {
      s += "<path d=\"" + path + "\" fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"2\"" +
           (series.dashed ? " stroke-dasharray=\"6,4\"" : "") + "/>\n";
    }
    if (series.markers) {
      for (const auto& [x, y] : series.points) {
        s += "<circle cx=\"" + number(sx(x)) + "\" cy=\"" + number(sy(y)) + "\" r=\"3.5\" fill=\"" + colour + "\"/>\n";
      }
    }
    const double ly = kTop + 14 + 20.0 * static_cast<double>(i);
    s += "<line x1=\"" + number(kLeft + plot_w + 12) + "\" y1=\"" + number(ly) + "\" x2=\"" +
         number(kLeft + plot_w + 36) + "\" y2=\"" + number(ly) + "\" stroke=\"" + colour + "\" stroke-width=\"2\"" +
         (series.dashed ? " stroke-dasharray=\"6,4\"" : "") + "/>\n";
    s += "<text x=\"" + number(kLeft + plot_w + 42) + "\" y=\"" + number(ly + 4) + "\">" + escape(series.label) +
         "</text>\n";
  }
  s += "</svg>\n";
  return s;
}

}  // namespace motl::tools
