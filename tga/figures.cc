#include "tga/figures.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

namespace tga {

namespace {

using Draw = std::function<void(cairo_t*)>;

cairo_status_t append(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

Figure render(int width, int height, const Draw& draw) {
  Figure fig;
  cairo_surface_t* img = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
  cairo_t* cr = cairo_create(img);
  draw(cr);
  cairo_destroy(cr);
  cairo_surface_write_to_png_stream(img, append, &fig.png);
  cairo_surface_destroy(img);
  cairo_surface_t* svg = cairo_svg_surface_create_for_stream(append, &fig.svg, width, height);
  cr = cairo_create(svg);
  draw(cr);
  cairo_destroy(cr);
  cairo_surface_finish(svg);
  cairo_surface_destroy(svg);
  return fig;
}

void text(cairo_t* cr, double x, double y, const std::string& s, double size, double align = 0, bool bold = false,
          bool vertical = false) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t ext;
  cairo_text_extents(cr, s.c_str(), &ext);
  cairo_save(cr);
  cairo_translate(cr, x, y);
  if (vertical) cairo_rotate(cr, -M_PI / 2);
  cairo_move_to(cr, -align * ext.width, 0);
  cairo_show_text(cr, s.c_str());
  cairo_restore(cr);
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// "Nice" tick step for a range.
double tick_step(double span) {
  const double raw = span / 5, p = std::pow(10, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * p) return m * p;
  return 10 * p;
}

// A plot panel: data (x, y) -> pixels inside [x0, x0 + w] x [y0, y0 + h].
struct Panel {
  double x0, y0, w, h, xmin, xmax, ymin, ymax;
  double px(double x) const { return x0 + (x - xmin) / (xmax - xmin) * w; }
  double py(double y) const { return y0 + h - (y - ymin) / (ymax - ymin) * h; }

  void axes(cairo_t* cr, const std::string& title, const std::string& xlabel, const std::string& ylabel) const {
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_rectangle(cr, x0, y0, w, h);
    cairo_stroke(cr);
    const double xs = tick_step(xmax - xmin), ys = tick_step(ymax - ymin);
    for (double x = std::ceil(xmin / xs) * xs; x <= xmax + 1e-9; x += xs) {
      cairo_move_to(cr, px(x), y0 + h);
      cairo_line_to(cr, px(x), y0 + h + 4);
      cairo_stroke(cr);
      text(cr, px(x), y0 + h + 16, fmt(std::abs(x) < 1e-12 ? 0 : x), 10, 0.5);
    }
    for (double y = std::ceil(ymin / ys) * ys; y <= ymax + 1e-9; y += ys) {
      cairo_move_to(cr, x0 - 4, py(y));
      cairo_line_to(cr, x0, py(y));
      cairo_stroke(cr);
      text(cr, x0 - 6, py(y) + 4, fmt(std::abs(y) < 1e-12 ? 0 : y), 10, 1);
    }
    text(cr, x0 + w / 2, y0 - 8, title, 12, 0.5, true);
    text(cr, x0 + w / 2, y0 + h + 32, xlabel, 11, 0.5);
    text(cr, x0 - 44, y0 + h / 2, ylabel, 11, 0.5, false, true);
  }
};

void class_colour(cairo_t* cr, int m, int classes, double alpha) {
  // Hues around the wheel, so neighbouring classes differ.
  const double h = std::fmod(m * 0.618033988749895, 1.0) * 6, c = 0.8, x = c * (1 - std::abs(std::fmod(h, 2) - 1));
  double r = 0, g = 0, b = 0;
  if (h < 1)
    r = c, g = x;
  else if (h < 2)
    r = x, g = c;
  else if (h < 3)
    g = c, b = x;
  else if (h < 4)
    g = x, b = c;
  else if (h < 5)
    r = x, b = c;
  else
    r = c, b = x;
  (void)classes;
  cairo_set_source_rgba(cr, r, g, b, alpha);
}

}  // namespace

Figure trajectory_figure(const ExperimentResult& e, int joint, int cycles) {
  const int W = 900, panel_h = 170, H = 70 + 4 * (panel_h + 70);
  const int n_cycles = std::min(cycles, static_cast<int>(e.downbeats.size()) - 1);
  const double t0 = e.downbeats.front(), t1 = e.downbeats[static_cast<size_t>(n_cycles)];
  const int frames = std::min(e.frames, static_cast<int>(std::floor((t1 - t0) * 100)) + 1);
  auto z_mm = [&](const Recording& r, int f) { return 1000 * r.at(f, joint).z(); };
  double lo = INFINITY, hi = -INFINITY;
  for (int f = 0; f < frames; ++f) {
    for (const Recording* r : {&e.captured}) lo = std::min(lo, z_mm(*r, f)), hi = std::max(hi, z_mm(*r, f));
    for (size_t k = 0; k < e.fixed.size(); ++k)
      for (const Recording* r : {&e.fixed[k], &e.varied[k]})
        lo = std::min(lo, z_mm(*r, f)), hi = std::max(hi, z_mm(*r, f));
  }
  const double pad = 0.08 * (hi - lo + 1);
  lo -= pad, hi += pad;
  return render(W, H, [&](cairo_t* cr) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, W / 2.0, 26,
         "Fig. 11: " + std::string(tga20_name(joint)) + " (joint " + std::to_string(joint + 1) +
             "), captured vs fixed vs variability, " + e.style + ", " + std::to_string(n_cycles) + " cycles",
         15, 0.5, true);
    for (size_t k = 0; k < e.fixed.size(); ++k) {
      const Panel p{80,        70.0 + static_cast<double>(k) * (panel_h + 70) + 20,
                    W - 110.0, static_cast<double>(panel_h),
                    0,         t1 - t0,
                    lo,        hi};
      // Cycle boundaries.
      cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
      cairo_set_line_width(cr, 1);
      for (int c = 0; c <= n_cycles; ++c) {
        const double x = p.px(e.downbeats[static_cast<size_t>(c)] - t0);
        cairo_move_to(cr, x, p.y0);
        cairo_line_to(cr, x, p.y0 + p.h);
      }
      cairo_stroke(cr);
      auto line = [&](const Recording& r, double red, double green, double blue, std::vector<double> dash) {
        cairo_set_source_rgb(cr, red, green, blue);
        cairo_set_line_width(cr, 1.6);
        cairo_set_dash(cr, dash.data(), static_cast<int>(dash.size()), 0);
        for (int f = 0; f < frames; ++f) {
          const double x = p.px(f / 100.0), y = p.py(z_mm(r, f));
          f == 0 ? cairo_move_to(cr, x, y) : cairo_line_to(cr, x, y);
        }
        cairo_stroke(cr);
        cairo_set_dash(cr, nullptr, 0, 0);
      };
      line(e.captured, 0, 0, 0, {});
      line(e.fixed[k], 0.1, 0.3, 0.9, {2, 3});
      line(e.varied[k], 0.85, 0.15, 0.1, {7, 4});
      const int res = e.models[k].resolution;
      p.axes(cr,
             "resolution " + std::to_string(res) + " (W = " + std::to_string(e.beats_per_bar * res) +
                 "): captured (solid), Fixed-" + std::to_string(res) + " (dotted), Variability-" + std::to_string(res) +
                 " (dashed)",
             "time from the first downbeat (s); grey lines: cycle boundaries", "height above centroid (mm)");
    }
  });
}

Figure point_cloud_figure(const Recording& rec, const MetricGrid& grid, int joint, const std::string& title) {
  const GridProjection proj = project_on_grid(rec, grid);
  const std::vector<Vec3>& pts = proj.joints[static_cast<size_t>(joint)];
  const int W = grid.classes();
  const std::vector<int> pred = lda_predict(pts, grid.metric_class, W);
  const JointTopology topo = summarise_classes(pts, grid.metric_class, W);
  // Principal axes of the cloud: the clearest 2-D view.
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : pts) mean += p / static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3& p : pts) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Vec3 a1 = es.eigenvectors().col(2), a2 = es.eigenvectors().col(1);
  auto project = [&](const Vec3& p) { return Eigen::Vector2d(1000 * (p - mean).dot(a1), 1000 * (p - mean).dot(a2)); };
  double lo1 = INFINITY, hi1 = -INFINITY, lo2 = INFINITY, hi2 = -INFINITY;
  for (const Vec3& p : pts) {
    const auto q = project(p);
    lo1 = std::min(lo1, q.x()), hi1 = std::max(hi1, q.x()), lo2 = std::min(lo2, q.y()), hi2 = std::max(hi2, q.y());
  }
  // Equal scales on both axes, so spheres stay round.
  const double span = std::max(hi1 - lo1, hi2 - lo2) * 1.1 + 1, c1 = (lo1 + hi1) / 2, c2 = (lo2 + hi2) / 2;
  const int size = 440, Wpx = 2 * size + 170, Hpx = size + 120;
  int discarded = 0;
  for (size_t i = 0; i < pts.size(); ++i) discarded += pred[i] != grid.metric_class[i];
  return render(Wpx, Hpx, [&](cairo_t* cr) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, Wpx / 2.0, 24, "Fig. 6: " + title, 15, 0.5, true);
    for (int side = 0; side < 2; ++side) {
      const Panel p{70.0 + side * (size + 80.0),
                    60,
                    static_cast<double>(size),
                    static_cast<double>(size),
                    c1 - span / 2,
                    c1 + span / 2,
                    c2 - span / 2,
                    c2 + span / 2};
      for (size_t i = 0; i < pts.size(); ++i) {
        const bool kept = pred[i] == grid.metric_class[i];
        if (side == 1 && !kept) continue;
        const auto q = project(pts[i]);
        class_colour(cr, grid.metric_class[i], W, side == 0 ? 0.75 : 0.9);
        cairo_new_sub_path(cr);
        cairo_arc(cr, p.px(q.x()), p.py(q.y()), 2.4, 0, 2 * M_PI);
        cairo_fill(cr);
      }
      if (side == 1)
        for (int m = 0; m < W; ++m) {
          const ClassSphere& s = topo.classes[static_cast<size_t>(m)];
          if (!s.present()) continue;
          const auto q = project(s.centroid);
          class_colour(cr, m, W, 1);
          cairo_set_line_width(cr, 1.5);
          cairo_new_path(cr);
          cairo_arc(cr, p.px(q.x()), p.py(q.y()), 1000 * s.radius / span * p.w, 0, 2 * M_PI);
          cairo_stroke(cr);
          cairo_set_source_rgb(cr, 0, 0, 0);
          text(cr, p.px(q.x()), p.py(q.y()) + 4, std::to_string(m), 10, 0.5, true);
        }
      p.axes(cr,
             side == 0
                 ? "before discrimination: " + std::to_string(pts.size()) + " points, " + std::to_string(W) + " classes"
                 : "after LDA: " + std::to_string(pts.size() - static_cast<size_t>(discarded)) +
                       " kept, spheres (centroid + radius)",
             "first principal axis (mm)", "second principal axis (mm)");
    }
  });
}

}  // namespace tga
