// Checks a screenshot for the view tests: prints the pixel variance and
// where the robot's light-grey pixels are, the orange (captured) and blue
// (synthesized) stick figures' and the cyan (selected body) pixels' (share
// of the image, centroid as a fraction of width and height); the share of
// the outer 3-pixel frame lit as the beat indicator (yellow: a beat, red:
// a downbeat); and the robot's head (centroid of its topmost 10 %, in
// pixels), where a test can click. Exit 1 if it cannot read the PNG.
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  cairo_surface_t* s = cairo_image_surface_create_from_png(argv[1]);
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) return 1;
  const int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s),
            stride = cairo_image_surface_get_stride(s);
  const unsigned char* px = cairo_image_surface_get_data(s);
  auto rgb = [&](int x, int y, int& r, int& g, int& b) {
    const uint32_t p = *reinterpret_cast<const uint32_t*>(px + y * stride + 4 * x);
    r = (p >> 16) & 255, g = (p >> 8) & 255, b = p & 255;
  };
  auto is_robot = [](int r, int g, int b) { return r > 140 && g > 140 && b > 140 && std::abs(r - b) < 40; };
  double sum = 0, sq = 0;
  struct Blob {
    double x = 0, y = 0;
    long n = 0;
    void add(int px, int py) { x += px, y += py, ++n; }
  } robot, orange, blue, cyan, head;
  long frame = 0, yellow = 0, red = 0;
  int top = h, bottom = -1;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      int r, g, b;
      rgb(x, y, r, g, b);
      const double l = (r + g + b) / 3.0;
      sum += l, sq += l * l;
      if (x < 3 || y < 3 || x >= w - 3 || y >= h - 3) {
        ++frame;
        if (r > 200 && g > 180 && b < 80) ++yellow;
        if (r > 200 && g < 80 && b < 80) ++red;
        continue;
      }
      // ginga's robots are light grey (0.8 albedo); the floor is blue, the sky dark.
      if (y <= h / 8) continue;  // the status line
      if (is_robot(r, g, b)) robot.add(x, y), top = std::min(top, y), bottom = std::max(bottom, y);
      if (r > 150 && g > 60 && g < 200 && b < 90) orange.add(x, y);
      if (b > 170 && r < 110 && g < 160) blue.add(x, y);
      if (r < 90 && g > 180 && b > 180) cyan.add(x, y);
    }
  for (int y = top; y <= top + 0.10 * (bottom - top) && bottom >= 0; ++y)
    for (int x = 3; x < w - 3; ++x) {
      int r, g, b;
      rgb(x, y, r, g, b);
      if (is_robot(r, g, b)) head.add(x, y);
    }
  const double n = static_cast<double>(w) * h, mean = sum / n;
  auto print = [&](const char* name, const Blob& c) {
    std::printf(" %s_share %.4f centroid %.3f %.3f", name, c.n / n, c.n ? c.x / c.n / w : -1, c.n ? c.y / c.n / h : -1);
  };
  std::printf("variance %.1f", sq / n - mean * mean);
  print("robot", robot);
  print("orange", orange);
  print("blue", blue);
  print("cyan", cyan);
  std::printf(" border_yellow %.3f border_red %.3f head %.0f %.0f\n", static_cast<double>(yellow) / frame,
              static_cast<double>(red) / frame, head.n ? head.x / head.n : -1, head.n ? head.y / head.n : -1);
  cairo_surface_destroy(s);
  return 0;
}
