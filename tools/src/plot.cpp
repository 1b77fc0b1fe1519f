#include "plot.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

namespace motl::tools {

namespace {

constexpr double kWidth = 760, kHeight = 440;
constexpr double kLeft = 70, kRight = 290, kTop = 40, kBottom = 60;
constexpr double kFontPt = 12, kTitlePt = 15;
// Matplotlib's first colours, so the figures read like the paper's.
constexpr double kColours[][3] = {{0.122, 0.467, 0.706}, {0.839, 0.153, 0.157}, {0.173, 0.627, 0.173},
                                  {1.000, 0.498, 0.055}, {0.580, 0.404, 0.741}, {0.549, 0.337, 0.294}};
constexpr std::size_t kColourCount = sizeof kColours / sizeof *kColours;

std::string number(double v, int decimals = 2) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

enum class Anchor { kStart, kMiddle, kEnd };

void text(cairo_t* cr, double x, double y, const std::string& s, Anchor anchor, double size = kFontPt) {
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  const double dx = anchor == Anchor::kStart ? 0.0 : anchor == Anchor::kMiddle ? -e.x_advance / 2 : -e.x_advance;
  cairo_move_to(cr, x + dx, y);
  cairo_show_text(cr, s.c_str());
}

void draw(cairo_t* cr, const PlotSpec& spec) {
  const double plot_w = kWidth - kLeft - kRight, plot_h = kHeight - kTop - kBottom;
  const double x_span = spec.x_max > spec.x_min ? spec.x_max - spec.x_min : 1.0;
  const double y_span = spec.y_max > spec.y_min ? spec.y_max - spec.y_min : 1.0;
  auto sx = [&](double x) { return kLeft + (x - spec.x_min) / x_span * plot_w; };
  auto sy = [&](double y) { return kTop + plot_h - (y - spec.y_min) / y_span * plot_h; };

  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  text(cr, kLeft + plot_w / 2, 22, spec.title, Anchor::kMiddle, kTitlePt);
  // Grid and ticks: five divisions on each axis (x: every whole number when asked for).
  cairo_set_line_width(cr, 1.0);
  const int x_divisions = spec.x_integer ? std::max(1, static_cast<int>(std::lround(x_span))) : 5;
  for (int i = 0; i <= std::max(5, x_divisions); ++i) {
    const bool has_x = i <= x_divisions, has_y = i <= 5;
    const double fx = spec.x_min + x_span * i / x_divisions, fy = spec.y_min + y_span * i / 5.0;
    cairo_set_source_rgb(cr, 0.867, 0.867, 0.867);
    if (has_x) {
      cairo_move_to(cr, sx(fx), kTop);
      cairo_line_to(cr, sx(fx), kTop + plot_h);
    }
    if (has_y) {
      cairo_move_to(cr, kLeft, sy(fy));
      cairo_line_to(cr, kLeft + plot_w, sy(fy));
    }
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    if (has_x) text(cr, sx(fx), kTop + plot_h + 18, number(fx, spec.x_integer ? 0 : 2), Anchor::kMiddle);
    if (has_y) text(cr, kLeft - 8, sy(fy) + 4, number(fy), Anchor::kEnd);
  }
  cairo_rectangle(cr, kLeft, kTop, plot_w, plot_h);
  cairo_stroke(cr);
  text(cr, kLeft + plot_w / 2, kHeight - 18, spec.x_label, Anchor::kMiddle);
  cairo_save(cr);
  cairo_translate(cr, 18, kTop + plot_h / 2);
  cairo_rotate(cr, -1.5707963267948966);
  text(cr, 0, 0, spec.y_label, Anchor::kMiddle);
  cairo_restore(cr);

  const double dash[] = {6.0, 4.0};
  for (std::size_t i = 0; i < spec.series.size(); ++i) {
    const PlotSeries& series = spec.series[i];
    const double* c = kColours[i % kColourCount];
    cairo_set_source_rgb(cr, c[0], c[1], c[2]);
    cairo_set_line_width(cr, 2.0);
    cairo_set_dash(cr, dash, series.dashed ? 2 : 0, 0.0);
    // The curve, clipped to the plot area.
    cairo_save(cr);
    cairo_rectangle(cr, kLeft, kTop, plot_w, plot_h);
    cairo_clip(cr);
    for (std::size_t p = 0; p < series.points.size(); ++p) {
      const auto& [x, y] = series.points[p];
      if (p == 0) {
        cairo_move_to(cr, sx(x), sy(y));
      } else {
        cairo_line_to(cr, sx(x), sy(y));
      }
    }
    cairo_stroke(cr);
    if (series.markers) {
      for (const auto& [x, y] : series.points) {
        cairo_arc(cr, sx(x), sy(y), 3.5, 0.0, 6.283185307179586);
        cairo_fill(cr);
      }
    }
    cairo_restore(cr);
    // The legend entry.
    const double ly = kTop + 14 + 20.0 * static_cast<double>(i);
    cairo_move_to(cr, kLeft + plot_w + 12, ly);
    cairo_line_to(cr, kLeft + plot_w + 36, ly);
    cairo_stroke(cr);
    cairo_set_dash(cr, dash, 0, 0.0);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, kLeft + plot_w + 42, ly + 4, series.label, Anchor::kStart);
  }
}

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};
using Surface = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using Context = std::unique_ptr<cairo_t, ContextDeleter>;

void check(cairo_status_t status, const std::filesystem::path& path) {
  if (status != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(path.string() + ": cannot write the plot (" + cairo_status_to_string(status) + ")");
  }
}

}  // namespace

std::vector<std::filesystem::path> write_plot(const PlotSpec& spec, const std::filesystem::path& base) {
  std::filesystem::path svg = base, png = base;
  svg += ".svg";
  png += ".png";
  {
    Surface surface(cairo_svg_surface_create(svg.c_str(), kWidth, kHeight));
    check(cairo_surface_status(surface.get()), svg);
    Context cr(cairo_create(surface.get()));
    draw(cr.get(), spec);
    check(cairo_status(cr.get()), svg);
    cairo_surface_finish(surface.get());
    check(cairo_surface_status(surface.get()), svg);
  }
  {
    Surface surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, static_cast<int>(kWidth), static_cast<int>(kHeight)));
    Context cr(cairo_create(surface.get()));
    draw(cr.get(), spec);
    check(cairo_status(cr.get()), png);
    check(cairo_surface_write_to_png(surface.get(), png.c_str()), png);
  }
  return {svg, png};
}

}  // namespace motl::tools
