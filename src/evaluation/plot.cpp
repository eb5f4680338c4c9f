#include "evaluation/plot.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "core/error.hpp"
#include "learning/features.hpp"
#include "core/fileio.hpp"

namespace anyrig {

namespace {

struct Rgb {
  double r, g, b;
};

// A palette of n distinguishable colours: hues spread by the golden angle, three lightness
// levels so that neighbours in index differ in more than hue.
Rgb palette(int i) {
  static const Rgb base[] = {{0.12, 0.47, 0.71}, {1.00, 0.50, 0.05}, {0.17, 0.63, 0.17}, {0.84, 0.15, 0.16},
                             {0.58, 0.40, 0.74}, {0.55, 0.34, 0.29}, {0.89, 0.47, 0.76}, {0.50, 0.50, 0.50},
                             {0.74, 0.74, 0.13}, {0.09, 0.75, 0.81}};
  if (i < 10) return base[i];
  const double h = std::fmod(i * 0.618033988749895, 1.0) * 6.0;
  const double s = (i % 3 == 0) ? 0.85 : (i % 3 == 1 ? 0.65 : 0.95);
  const double v = (i % 2 == 0) ? 0.60 : 0.85;
  const int hi = static_cast<int>(h) % 6;
  const double f = h - std::floor(h), p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (hi) {
    case 0: return {v, t, p};
    case 1: return {q, v, p};
    case 2: return {p, v, t};
    case 3: return {p, q, v};
    case 4: return {t, p, v};
    default: return {v, p, q};
  }
}

struct Canvas {
  cairo_surface_t* surface = nullptr;
  cairo_t* cr = nullptr;
  Canvas(int w, int h) {
    surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
    cr = cairo_create(surface);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  }
  ~Canvas() {
    cairo_destroy(cr);
    cairo_surface_destroy(surface);
  }
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  void colour(const Rgb& c, double a = 1.0) { cairo_set_source_rgba(cr, c.r, c.g, c.b, a); }
  void black() { cairo_set_source_rgb(cr, 0, 0, 0); }
  // align: 0 left, 0.5 centre, 1 right; the baseline sits at y + size * 0.35 (vertically centred)
  void text(double x, double y, const std::string& s, double size, double align = 0.0, bool bold = false,
            double angle = 0.0) {
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, size);
    cairo_text_extents_t e;
    cairo_text_extents(cr, s.c_str(), &e);
    cairo_save(cr);
    cairo_translate(cr, x, y);
    cairo_rotate(cr, angle);
    cairo_move_to(cr, -align * e.x_advance, size * 0.35);
    cairo_show_text(cr, s.c_str());
    cairo_restore(cr);
  }
  void save(const std::string& path) {
    cairo_surface_flush(surface);
    std::string bytes;
    const auto st = cairo_surface_write_to_png_stream(
        surface,
        [](void* closure, const unsigned char* data, unsigned int length) {
          static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
          return CAIRO_STATUS_SUCCESS;
        },
        &bytes);
    if (st != CAIRO_STATUS_SUCCESS) throw InputError(path, 0, std::string("cannot encode PNG: ") + cairo_status_to_string(st));
    write_file_atomic(path, bytes);
  }
};

std::vector<double> nice_ticks(double lo, double hi, int target = 5) {
  std::vector<double> t;
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step)
    t.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  return t;
}

std::string tick_label(double v, double step) {
  char buf[32];
  const int digits = step >= 1 ? 0 : std::min(4, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// A rectangle of the canvas with data ranges and axes.
struct Panel {
  double x, y, w, h;  // pixels
  double x0, x1, y0, y1;  // data
  double px(double v) const { return x + (v - x0) / (x1 - x0) * w; }
  double py(double v) const { return y + h - (v - y0) / (y1 - y0) * h; }
};

void draw_axes(Canvas& c, const Panel& p, const std::string& title, const std::string& xlabel,
               const std::string& ylabel, double font = 15, bool grid = true) {
  cairo_t* cr = c.cr;
  const auto xt = nice_ticks(p.x0, p.x1, 6), yt = nice_ticks(p.y0, p.y1, 4);
  const double xs = xt.size() > 1 ? xt[1] - xt[0] : 1, ys = yt.size() > 1 ? yt[1] - yt[0] : 1;
  cairo_set_line_width(cr, 1);
  if (grid) {
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    for (double v : xt) cairo_move_to(cr, p.px(v), p.y), cairo_line_to(cr, p.px(v), p.y + p.h);
    for (double v : yt) cairo_move_to(cr, p.x, p.py(v)), cairo_line_to(cr, p.x + p.w, p.py(v));
    cairo_stroke(cr);
  }
  c.black();
  cairo_set_line_width(cr, 1.5);
  cairo_rectangle(cr, p.x, p.y, p.w, p.h);
  cairo_stroke(cr);
  cairo_set_line_width(cr, 1);
  for (double v : xt) {
    cairo_move_to(cr, p.px(v), p.y + p.h), cairo_line_to(cr, p.px(v), p.y + p.h + 5);
    c.text(p.px(v), p.y + p.h + 8 + font * 0.5, tick_label(v, xs), font * 0.85, 0.5);
  }
  for (double v : yt) {
    cairo_move_to(cr, p.x - 5, p.py(v)), cairo_line_to(cr, p.x, p.py(v));
    c.text(p.x - 8, p.py(v), tick_label(v, ys), font * 0.85, 1.0);
  }
  cairo_stroke(cr);
  if (!title.empty()) c.text(p.x + p.w / 2, p.y - font * 0.9, title, font * 1.05, 0.5, true);
  if (!xlabel.empty()) c.text(p.x + p.w / 2, p.y + p.h + 12 + font * 1.6, xlabel, font * 0.9, 0.5);
  if (!ylabel.empty()) c.text(p.x - 10 - font * 3.4, p.y + p.h / 2, ylabel, font * 0.9, 0.5, false, -M_PI / 2);
}

void clip_to(Canvas& c, const Panel& p) {
  cairo_save(c.cr);
  cairo_rectangle(c.cr, p.x, p.y, p.w, p.h);
  cairo_clip(c.cr);
}

void check_shape(const std::string& path, const RowMatrix& a, const RowMatrix& b, int frames) {
  if (frames < 1 || a.rows() != b.rows() || a.cols() != b.cols() || a.cols() != kChannels * frames)
    throw std::invalid_argument(path + ": figure data of mismatched shape");
}

// The range of channel `ch` over every joint and frame of the true and generated curves, padded
// by a twentieth; one unit either side when flat.
std::pair<double, double> channel_range(const CurveFigure& f, int ch) {
  const int n = static_cast<int>(f.truth.rows()), T = f.frames;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const RowMatrix* m : {&f.truth, &f.predicted})
    for (int j = 0; j < n; ++j)
      for (int t = 0; t < T; ++t) {
        const double v = (*m)(j, target_index(ch, t, T));
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
      }
  if (!(hi > lo)) lo -= 1, hi += 1;
  const double pad = 0.05 * (hi - lo);
  return {lo - pad, hi + pad};
}

// One line per joint of channel `ch` of `m`, coloured by joint.
void draw_channel(Canvas& c, const Panel& p, const RowMatrix& m, int ch, int T) {
  clip_to(c, p);
  cairo_set_line_width(c.cr, 1.8);
  for (int j = 0; j < m.rows(); ++j) {
    c.colour(palette(j), 0.9);
    for (int t = 0; t < T; ++t) {
      const double v = m(j, target_index(ch, t, T));
      if (t == 0) cairo_move_to(c.cr, p.px(t), p.py(v));
      else cairo_line_to(c.cr, p.px(t), p.py(v));
    }
    cairo_stroke(c.cr);
  }
  cairo_restore(c.cr);
}

// The joints' colours and names in a column from (x, y), rows fitted into `height`.
void draw_joint_legend(Canvas& c, double x, double y, double height, const std::vector<std::string>& names, int n) {
  c.black();
  c.text(x, y - 20, "joints", 18, 0.0, true);
  const double row = std::min(34.0, height / std::max(1, n));
  for (int j = 0; j < n; ++j) {
    const double yj = y + 10 + j * row;
    c.colour(palette(j));
    cairo_set_line_width(c.cr, 5);
    cairo_move_to(c.cr, x, yj), cairo_line_to(c.cr, x + 36, yj);
    cairo_stroke(c.cr);
    c.black();
    const std::string name = j < static_cast<int>(names.size()) ? names[j] : std::to_string(j);
    c.text(x + 46, yj, std::to_string(j) + " " + name, std::min(17.0, row * 0.6));
  }
}

}  // namespace

void write_curve_figure(const std::string& path, const CurveFigure& f) {
  check_shape(path, f.truth, f.predicted, f.frames);
  const int n = static_cast<int>(f.truth.rows()), T = f.frames;
  const double pw = 700, ph = 250, left = 110, gap = 120, top = 150, vgap = 95, legend_w = 300;
  const int W = static_cast<int>(left + 2 * pw + gap + 60 + legend_w);
  const int H = static_cast<int>(top + 6 * (ph + vgap) + 20);
  Canvas c(W, H);
  c.black();
  c.text(left, 40, f.title, 26, 0.0, true);
  c.text(left, 80, f.subtitle, 18);
  c.text(left, 112, "one line per joint (colour = joint, see the legend); x: frame at 30 fps; each row shares its y range",
         16);
  static const char* names[] = {"translation x", "translation y", "translation z",
                                "rotation x",    "rotation y",    "rotation z"};
  static const char* units[] = {"height 1", "height 1", "height 1", "deg", "deg", "deg"};
  for (int ch = 0; ch < kChannels; ++ch) {
    const auto [lo, hi] = channel_range(f, ch);
    for (int side = 0; side < 2; ++side) {
      Panel p{left + side * (pw + gap), top + ch * (ph + vgap), pw, ph, 0, static_cast<double>(T - 1), lo, hi};
      const std::string title = std::string(side == 0 ? "true: " : "generated: ") + names[ch] +
                                (ch >= 3 ? " (ZYX order)" : "");
      draw_axes(c, p, title, ch == 5 ? "frame" : "", std::string(names[ch]) + " (" + units[ch] + ")");
      draw_channel(c, p, side == 0 ? f.truth : f.predicted, ch, T);
    }
  }
  const double ly = top;
  draw_joint_legend(c, left + 2 * pw + gap + 50, ly, H - ly - 40, f.joint_names, n);
  c.save(path);
}

namespace {

// One view of the cluster figure: every point on axes `h` (horizontal) and y, coloured by its
// cluster, and each non-empty cluster's index beside its mean.
void draw_cluster_view(Canvas& c, const Panel& p, const ClusterFigure& f, int h, const std::vector<int>& sizes) {
  clip_to(c, p);
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    c.colour(palette(f.labels[i]), 0.75);
    cairo_arc(c.cr, p.px(f.points[i][h]), p.py(f.points[i][1]), 4.0, 0, 2 * M_PI);
    cairo_fill(c.cr);
  }
  for (int q = 0; q < static_cast<int>(sizes.size()); ++q) {
    if (sizes[q] == 0) continue;
    double mh = 0, my = 0;
    for (std::size_t i = 0; i < f.points.size(); ++i)
      if (f.labels[i] == q) mh += f.points[i][h], my += f.points[i][1];
    mh /= sizes[q], my /= sizes[q];
    cairo_set_source_rgba(c.cr, 1, 1, 1, 0.8);
    cairo_arc(c.cr, p.px(mh) + 12, p.py(my), 10, 0, 2 * M_PI);
    cairo_fill(c.cr);
    c.colour(palette(q));
    c.text(p.px(mh) + 12, p.py(my), std::to_string(q), 13, 0.5, true);
  }
  cairo_restore(c.cr);
}

// Each cluster's colour and size in a column from (x, top), rows fitted into `height`.
void draw_cluster_legend(Canvas& c, double x, double top, double height, const std::vector<int>& sizes) {
  const int k = static_cast<int>(sizes.size());
  c.black();
  c.text(x, top - 20, "cluster (joints)", 18, 0.0, true);
  const double row = std::min(32.0, height / std::max(1, k));
  for (int q = 0; q < k; ++q) {
    const double y = top + 12 + q * row;
    c.colour(palette(q));
    cairo_arc(c.cr, x + 12, y, 8, 0, 2 * M_PI);
    cairo_fill(c.cr);
    c.black();
    c.text(x + 30, y, std::to_string(q) + "  (" + std::to_string(sizes[q]) + ")", std::min(17.0, row * 0.62));
  }
}

}  // namespace

void write_cluster_figure(const std::string& path, const ClusterFigure& f) {
  if (f.points.size() != f.labels.size() || f.points.empty())
    throw std::invalid_argument(path + ": cluster figure needs one label per point");
  int k = f.k;
  for (int l : f.labels) k = std::max(k, l + 1);
  std::vector<int> sizes(k, 0);
  for (int l : f.labels) ++sizes[l];
  double lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::numeric_limits<double>::infinity(), hi[a] = -lo[a];
    for (const Vec3& p : f.points) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
  }
  const double ymin = lo[1] - 0.03, ymax = hi[1] + 0.03;
  const double ph = 1000, scale = ph / (ymax - ymin);
  const double wx = (hi[0] - lo[0] + 0.1) * scale, wz = (hi[2] - lo[2] + 0.1) * scale;
  const double left = 110, gap = 140, top = 170, legend_w = 330;
  const int W = static_cast<int>(left + wx + gap + wz + 80 + legend_w);
  const int H = static_cast<int>(top + ph + 110);
  Canvas c(W, H);
  c.black();
  c.text(left, 40, f.title, 26, 0.0, true);
  c.text(left, 80, f.subtitle, 18);
  c.text(left, 112,
         "every dot is one joint of one skeleton, coloured by its cluster; the number at each cluster's mean is its "
         "index; both views at the same scale",
         16);
  struct View {
    int h;  // horizontal axis
    double x0, w;
    std::string title, xlabel;
  };
  const View views[2] = {{0, left, wx, "front view (x right, y up)", "x (height 1)"},
                         {2, left + wx + gap, wz, "side view (z forward, y up)", "z (height 1)"}};
  for (const View& v : views) {
    Panel p{v.x0, top, v.w, ph, lo[v.h] - 0.05, hi[v.h] + 0.05, ymin, ymax};
    draw_axes(c, p, v.title, v.xlabel, "y (height 1)", 16);
    draw_cluster_view(c, p, f, v.h, sizes);
  }
  draw_cluster_legend(c, left + wx + gap + wz + 70, top, ph + 40, sizes);
  c.save(path);
}

namespace {

// Joint j's world position at frame t from the translation part of `m` (joints x 6T).
Vec3 position_at(const RowMatrix& m, int j, int t, int T) {
  return Vec3(m(j, target_index(0, t, T)), m(j, target_index(1, t, T)), m(j, target_index(2, t, T)));
}

// One panel of the pose figure: the ground, then the bones coloured by the side of their child
// joint, then the joints.
void draw_pose(Canvas& c, const Panel& p, const PoseFigure& f, const RowMatrix& m, int t,
               const std::vector<int>& side) {
  const int n = static_cast<int>(f.parents.size()), T = f.frames;
  const Rgb colours[3] = {{0.85, 0.2, 0.15}, {0.15, 0.15, 0.15}, {0.15, 0.35, 0.85}};
  clip_to(c, p);
  cairo_set_source_rgb(c.cr, 0.55, 0.45, 0.35);
  cairo_set_line_width(c.cr, 2);
  cairo_move_to(c.cr, p.x, p.py(0)), cairo_line_to(c.cr, p.x + p.w, p.py(0));
  cairo_stroke(c.cr);
  cairo_set_line_width(c.cr, 3.5);
  cairo_set_line_cap(c.cr, CAIRO_LINE_CAP_ROUND);
  for (int j = 0; j < n; ++j) {
    const int par = f.parents[j];
    if (par < 0) continue;
    const Vec3 a = position_at(m, j, t, T), b = position_at(m, par, t, T);
    c.colour(colours[side[j] + 1], 0.85);
    cairo_move_to(c.cr, p.px(a.z()), p.py(a.y())), cairo_line_to(c.cr, p.px(b.z()), p.py(b.y()));
    cairo_stroke(c.cr);
  }
  for (int j = 0; j < n; ++j) {
    const Vec3 a = position_at(m, j, t, T);
    c.colour(colours[side[j] + 1]);
    cairo_arc(c.cr, p.px(a.z()), p.py(a.y()), 4.5, 0, 2 * M_PI);
    cairo_fill(c.cr);
  }
  cairo_restore(c.cr);
}

}  // namespace

void write_pose_figure(const std::string& path, const PoseFigure& f) {
  check_shape(path, f.truth, f.predicted, f.frames);
  const int n = static_cast<int>(f.truth.rows()), T = f.frames;
  if (static_cast<int>(f.parents.size()) != n) throw std::invalid_argument(path + ": one parent per joint");
  std::vector<int> show;
  for (int s : f.show)
    if (s >= 0 && s < T) show.push_back(s);
  if (show.empty()) show.push_back(0);
  if (f.centre < 0 || f.centre >= n) throw std::invalid_argument(path + ": the centre joint is not in the skeleton");
  // side of each joint from the true first frame: +x or -x of the centre joint
  std::vector<int> side(n, 0);
  const double rx = position_at(f.truth, f.centre, 0, T).x();
  for (int j = 0; j < n; ++j) {
    const double d = position_at(f.truth, j, 0, T).x() - rx;
    side[j] = d > 0.03 ? 1 : (d < -0.03 ? -1 : 0);
  }
  double ymin = 0, ymax = 0;
  for (const RowMatrix* m : {&f.truth, &f.predicted})
    for (int t : show)
      for (int j = 0; j < n; ++j)
        ymin = std::min(ymin, position_at(*m, j, t, T).y()), ymax = std::max(ymax, position_at(*m, j, t, T).y());
  ymin -= 0.05, ymax += 0.05;
  const double half = 0.5;  // half width of each panel in height units
  const double ph = 400, pw = ph * (2 * half) / (ymax - ymin), left = 130, gap = 55, top = 215, vgap = 120;
  const int cols = static_cast<int>(show.size());
  const int W = static_cast<int>(left + cols * (pw + gap) + 20);
  const int H = static_cast<int>(top + 2 * (ph + vgap) + 40);
  Canvas c(W, H);
  c.black();
  c.text(left, 40, f.title, 28, 0.0, true);
  c.text(left, 82, f.subtitle, 20);
  c.text(left, 116, "world positions from the translation curves; each panel is centred on that skeleton's own root "
                    "(its z in the panel's title);",
         19);
  c.text(left, 146, "blue: joints at +x of the root (left side), red: -x (right side), black: centre line; brown: the ground",
         19);
  for (int row = 0; row < 2; ++row) {
    const RowMatrix& m = row == 0 ? f.truth : f.predicted;
    const double y0 = top + row * (ph + vgap);
    c.text(30, y0 + ph / 2, row == 0 ? "true" : "generated", 22, 0.5, true, -M_PI / 2);
    for (int q = 0; q < cols; ++q) {
      const int t = show[q];
      const double rz = position_at(m, f.centre, t, T).z();
      Panel p{left + q * (pw + gap), y0, pw, ph, rz - half, rz + half, ymin, ymax};
      char title[96];
      std::snprintf(title, sizeof title, "frame %d (%.2f s), root z %.2f", t, t / f.fps, rz);
      draw_axes(c, p, title, "z (height 1)", q == 0 ? "y (height 1)" : "", 17, true);
      draw_pose(c, p, f, m, t, side);
    }
  }
  c.save(path);
}

void write_series_figure(const std::string& path, const SeriesFigure& f) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : f.series) {
    if (s.x.size() != s.y.size()) throw std::invalid_argument(path + ": a series needs one y per x");
    for (std::size_t i = 0; i < s.x.size(); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
        x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]), y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
  }
  if (!(x1 > x0)) x0 = 0, x1 = 1;
  if (!(y1 > y0)) y0 -= 1, y1 += 1;
  const double pad = 0.06 * (y1 - y0);
  const double left = 120, top = 150, pw = 1100, ph = 480, legend_w = 420;
  Canvas c(static_cast<int>(left + pw + 60 + legend_w), static_cast<int>(top + ph + 110));
  c.black();
  c.text(left, 40, f.title, 26, 0.0, true);
  c.text(left, 82, f.subtitle, 18);
  Panel p{left, top, pw, ph, x0, x1, y0 - pad, y1 + pad};
  draw_axes(c, p, "", f.xlabel, f.ylabel, 16);
  clip_to(c, p);
  for (const auto& s : f.series) {
    c.colour(palette(s.colour));
    cairo_set_line_width(c.cr, 2.5);
    const double dash[] = {9.0, 6.0};
    cairo_set_dash(c.cr, dash, s.dashed ? 2 : 0, 0);
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (i == 0) cairo_move_to(c.cr, p.px(s.x[i]), p.py(s.y[i]));
      else cairo_line_to(c.cr, p.px(s.x[i]), p.py(s.y[i]));
    }
    cairo_stroke(c.cr);
  }
  cairo_set_dash(c.cr, nullptr, 0, 0);
  cairo_restore(c.cr);
  const double lx = left + pw + 50;
  for (std::size_t i = 0; i < f.series.size(); ++i) {
    const double y = top + 15 + 36.0 * static_cast<double>(i);
    c.colour(palette(f.series[i].colour));
    cairo_set_line_width(c.cr, 4);
    const double dash[] = {9.0, 6.0};
    cairo_set_dash(c.cr, dash, f.series[i].dashed ? 2 : 0, 0);
    cairo_move_to(c.cr, lx, y), cairo_line_to(c.cr, lx + 40, y);
    cairo_stroke(c.cr);
    cairo_set_dash(c.cr, nullptr, 0, 0);
    c.black();
    c.text(lx + 52, y, f.series[i].name, 16);
  }
  c.save(path);
}

}  // namespace anyrig
