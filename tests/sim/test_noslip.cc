#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "retarget/robot.h"
#include "sim/foot_slip.h"
#include "sim/sim.h"
#include "test_util.h"

// ginga_h.xml's contact settings (its cone and noslip pass) on a hand-built
// scene: one ginga_h foot loaded with half the robot (68.6 kg), pushed sideways
// on ginga_h's floor. MuJoCo's soft contact lets a foot creep under any
// tangential load; the noslip pass must remove that creep everywhere inside
// the friction cone, and a load outside the cone must still slide (and be
// counted by the foot-slip check).
namespace {

constexpr double kMassKg = 34.3, kFriction = 0.9, kG = 9.81;

// The foot box of ginga_h on ginga_h's floor, with the model's cone and
// noslip iterations (from the compiled ginga_h.xml).
retarget::ModelPtr foot_scene(const std::string& cone, int noslip_iterations) {
  char xml[1500];
  std::snprintf(xml, sizeof xml, R"(<mujoco><option timestep="0.002" cone="%s" noslip_iterations="%d"/>
    <worldbody><geom name="floor" type="plane" size="0 0 0.05" condim="3" friction="%g 0.01 0.001"/>
      <body name="foot" pos="0 0 0.03"><freejoint/>
        <geom type="box" size="0.12 0.05 0.025" mass="%g" condim="3" friction="%g 0.01 0.001"/></body>
    </worldbody></mujoco>)",
                cone.c_str(), noslip_iterations, kFriction, kMassKg, kFriction);
  const std::string path = (test_util::temp_dir("noslip") / "foot.xml").string();
  std::FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(xml, f);
  std::fclose(f);
  return retarget::load_model(path);
}

struct Push {
  double moved_m = 0;  // the foot's horizontal travel under the push
  double slip_m = 0;   // what the certificate's foot-slip measure adds up
};

// Settles the foot for 1 s, then pushes it horizontally along `heading`
// (rad) with `cone_share` x mu m g for `seconds`, at the sole's height (a
// force at the COM with the moment that moves it to the sole plane): the
// foot stays flat, friction alone holds it.
Push push_foot(const mjModel* m, double cone_share, double heading, double seconds) {
  retarget::DataPtr d = retarget::make_data(m);
  for (int k = 0; k < 500; ++k) mj_step(m, d.get());
  const Eigen::Vector2d start(d->qpos[0], d->qpos[1]);
  const double force = cone_share * kFriction * kMassKg * kG;
  sim::FootSlip slip(0.1);
  Push out;
  for (int k = 0; k < static_cast<int>(std::lround(seconds / m->opt.timestep)); ++k) {
    const double fx = force * std::cos(heading), fy = force * std::sin(heading), h = 0.025;  // COM above the sole
    d->xfrc_applied[6] = fx, d->xfrc_applied[7] = fy, d->xfrc_applied[9] = h * fy, d->xfrc_applied[10] = -h * fx;
    mj_step(m, d.get());
    out.slip_m = slip.observe(1, Eigen::Vector2d(d->qpos[0], d->qpos[1]), d->ncon >= 3, true, m->opt.timestep);
  }
  out.moved_m = (Eigen::Vector2d(d->qpos[0], d->qpos[1]) - start).norm();
  return out;
}

// The model's noslip pass removes creep inside the whole friction cone and
// keeps sliding outside it.
void holds_inside_slides_outside(const mjModel* h) {
  REQUIRE(h->opt.noslip_iterations > 0);
  const std::string cone = h->opt.cone == mjCONE_ELLIPTIC ? "elliptic" : "pyramidal";
  const retarget::ModelPtr noslip = foot_scene(cone, h->opt.noslip_iterations), soft = foot_scene(cone, 0);
  // Inside the cone, up to 95 % of it, along an axis and diagonally: the
  // soft contact alone creeps millimetres, the noslip pass holds the foot.
  for (const double share : {0.3, 0.6, 0.95})
    for (const double heading : {0.0, M_PI / 4}) {
      INFO("share of the cone " << share << ", heading " << heading);
      CHECK(push_foot(soft.get(), share, heading, 2).moved_m > 1e-3);
      const Push held = push_foot(noslip.get(), share, heading, 2);
      CHECK(held.moved_m < 1e-4);
      CHECK(held.slip_m == 0);
    }
  // Outside the cone the foot slides as Coulomb friction says,
  // x = (F / m - mu g) t^2 / 2 (0.3 s: 80-200 mm), along either axis of
  // the foot, and the foot-slip check fails it (a sliding box hops on
  // MuJoCo's contacts, so the flat-foot measure sees part of the path).
  for (const double share : {1.2, 1.5})
    for (const double heading : {0.0, M_PI / 2}) {
      INFO("share of the cone " << share << ", heading " << heading);
      const double expected = 0.5 * (share - 1) * kFriction * kG * 0.3 * 0.3;
      const Push slid = push_foot(noslip.get(), share, heading, 0.3);
      CHECK(slid.moved_m == Approx(expected).epsilon(0.03));
      CHECK(slid.slip_m > sim::CheckThresholds{}.max_foot_slip_m);
    }
}
}  // namespace

TEST_CASE("ginga_h's noslip pass removes creep inside the whole friction cone and keeps sliding outside it", "[sim]") {
  holds_inside_slides_outside(
      retarget::load_model(std::string(GINGA_SOURCE_DIR) + "/models/ginga_h/ginga_h.xml").get());
}

TEST_CASE("The G1's scene runs a noslip pass that holds a foot inside the whole friction cone", "[sim]") {
  if (!std::filesystem::exists(test_util::shared_data("../robots/unitree_g1/g1.xml"))) {
    WARN("../shared/robots/unitree_g1 absent: the G1 case is skipped");
    return;
  }
  holds_inside_slides_outside(
      retarget::load_model(std::string(GINGA_SOURCE_DIR) + "/models/unitree_g1/scene.xml").get());
}
