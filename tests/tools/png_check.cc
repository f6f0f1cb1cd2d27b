// Checks a screenshot for the view test: prints the pixel variance and
// where the robot's light-grey pixels are, and the orange (captured) and
// blue (synthesized) stick figures' (share of the image, centroid as a
// fraction of width and height). Exit 1 if it cannot read the PNG.
#include <cairo.h>

#include <cmath>
#include <cstdint>
#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  cairo_surface_t* s = cairo_image_surface_create_from_png(argv[1]);
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) return 1;
  const int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s), stride = cairo_image_surface_get_stride(s);
  const unsigned char* px = cairo_image_surface_get_data(s);
  double sum = 0, sq = 0;
  struct Blob {
    double x = 0, y = 0;
    long n = 0;
    void add(int px, int py) { x += px, y += py, ++n; }
  } robot, orange, blue;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint32_t p = *reinterpret_cast<const uint32_t*>(px + y * stride + 4 * x);
      const int r = (p >> 16) & 255, g = (p >> 8) & 255, b = p & 255;
      const double l = (r + g + b) / 3.0;
      sum += l, sq += l * l;
      // ginga's robots are light grey (0.8 albedo); the floor is blue, the sky dark.
      if (y <= h / 8) continue;  // the status line
      if (r > 140 && g > 140 && b > 140 && std::abs(r - b) < 40) robot.add(x, y);
      if (r > 150 && g > 60 && g < 200 && b < 90) orange.add(x, y);
      if (b > 170 && r < 110 && g < 160) blue.add(x, y);
    }
  const double n = static_cast<double>(w) * h, mean = sum / n;
  auto print = [&](const char* name, const Blob& c) {
    std::printf(" %s_share %.4f centroid %.3f %.3f", name, c.n / n, c.n ? c.x / c.n / w : -1, c.n ? c.y / c.n / h : -1);
  };
  std::printf("variance %.1f", sq / n - mean * mean);
  print("robot", robot);
  print("orange", orange);
  print("blue", blue);
  std::printf("\n");
  cairo_surface_destroy(s);
  return 0;
}
