// Progress of a long step on stderr, with elapsed time and ETA: redrawn in
// place on a terminal, every 10 % in a log; silent with --quiet.
#pragma once
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace ginga_cli {

class Progress {
 public:
  Progress(std::string label, int total, std::string unit = "")
      : label_(std::move(label)),
        unit_(std::move(unit)),
        total_(total < 1 ? 1 : total),
        tty_(isatty(fileno(stderr))),
        start_(std::chrono::steady_clock::now()) {}
  static bool& quiet() {
    static bool q = false;
    return q;
  }
  void update(int done) {
    const int decile = 10 * done / total_;
    if (quiet() || (!tty_ && decile == last_decile_ && done != total_)) return;
    last_decile_ = decile;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = done > 0 ? elapsed * (total_ - done) / done : 0;
    const int width = 30, filled = width * done / total_;
    std::fprintf(stderr, "%s%s [%s%s] %3d %%  %d/%d%s  %.0f s, ETA %.0f s%s", tty_ ? "\r" : "", label_.c_str(),
                 std::string(static_cast<size_t>(filled), '#').c_str(),
                 std::string(static_cast<size_t>(width - filled), ' ').c_str(), 100 * done / total_, done, total_,
                 unit_.c_str(), elapsed, eta, tty_ && done < total_ ? "" : "\n");
    std::fflush(stderr);
  }
  void finish() {
    if (tty_ && last_decile_ < 10 && !quiet()) std::fprintf(stderr, "\n");
  }

 private:
  std::string label_, unit_;
  int total_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  int last_decile_ = -1;
};

}  // namespace ginga_cli
