// Foot slip over a whole dance (the certificate's "foot slip" check).
#pragma once
#include <Eigen/Core>

#include <map>

namespace sim {

// A flat foot's slip, added up over the dance: the anchor moves with the
// foot as it creeps (past a 1 mm dead band, so jitter adds nothing) and
// survives brief losses of contact; only a real step (off the floor longer
// than max_tipping_s) puts it down anew.
class FootSlip {
 public:
  explicit FootSlip(double step_s) : step_s_(step_s) {}
  // The foot's accumulated slip so far.
  double observe(int body, const Eigen::Vector2d& at, bool flat, bool dancing, double dt) {
    Foot& f = feet_[body];
    if (!flat) {
      f.off_s += dt;
      return f.slip;
    }
    if (!f.anchored || f.off_s > step_s_ || !dancing) f.anchor = at, f.anchored = true;
    f.off_s = 0;
    if (const double moved = (at - f.anchor).norm(); moved > 0.001) f.slip += moved, f.anchor = at;
    return f.slip;
  }
  void lifted_all_but(const std::map<int, int>& in_contact, double dt) {
    for (auto& [body, f] : feet_)
      if (!in_contact.count(body)) f.off_s += dt;
  }

 private:
  struct Foot {
    Eigen::Vector2d anchor = Eigen::Vector2d::Zero();
    bool anchored = false;
    double off_s = 0, slip = 0;
  };
  double step_s_;
  std::map<int, Foot> feet_;
};

}  // namespace sim
