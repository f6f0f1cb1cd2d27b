#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "retarget/robot.h"
#include "sim/foot_slip.h"
#include "sim/sim.h"
#include "test_util.h"

// A robot's own foot on its own floor: the collision geoms of one foot
// (from the compiled scene), loaded with half the robot's mass, pushed
// sideways. MuJoCo's soft contact lets a foot creep under any tangential
// load; the noslip pass must remove that creep everywhere inside the
// friction cone, and a load outside the cone must still slide (and be
// counted by the foot-slip check).
namespace {

constexpr double kG = 9.81, kComAboveSoleM = 0.025;

std::string numbers(const double* x, int n) {
  std::string out;
  char buf[32];
  for (int k = 0; k < n; ++k) std::snprintf(buf, sizeof buf, "%s%.17g", k ? " " : "", x[k]), out += buf;
  return out;
}

// A geom's shape and contact parameters as MJCF attributes, moved by `shift`.
std::string geom_xml(const mjModel* m, int g, const Eigen::Vector3d& shift = Eigen::Vector3d::Zero()) {
  static const char* const kTypes[] = {"plane", "hfield", "sphere", "capsule", "ellipsoid", "cylinder", "box"};
  REQUIRE(m->geom_type[g] <= mjGEOM_BOX);
  mjtNum friction[3], solref[2], solimp[5];
  mju_copy(friction, m->geom_friction + 3 * g, 3), mju_copy(solref, m->geom_solref + 2 * g, 2);
  mju_copy(solimp, m->geom_solimp + 5 * g, 5);
  const Eigen::Vector3d pos =
      Eigen::Vector3d(m->geom_pos[3 * g], m->geom_pos[3 * g + 1], m->geom_pos[3 * g + 2]) + shift;
  return std::string("<geom type=\"") + kTypes[m->geom_type[g]] + "\" size=\"" + numbers(m->geom_size + 3 * g, 3) +
         "\" pos=\"" + numbers(pos.data(), 3) + "\" quat=\"" + numbers(m->geom_quat + 4 * g, 4) + "\" friction=\"" +
         numbers(friction, 3) + "\" condim=\"" + std::to_string(m->geom_condim[g]) + "\" priority=\"" +
         std::to_string(m->geom_priority[g]) + "\" solref=\"" + numbers(solref, 2) + "\" solimp=\"" +
         numbers(solimp, 5) + "\" margin=\"" + numbers(m->geom_margin + g, 1) + "\"/>\n";
}

struct FootScene {
  retarget::ModelPtr m;
  double mass_kg = 0;
};

// The scene's foot body `foot` alone on a free joint, its sole on the
// scene's floor (the world geom "floor"), with half the robot's mass
// kComAboveSoleM above the middle of the sole, the inertia of a solid block
// over the sole's footprint that high (the body's origin at that COM); the
// scene's timestep, integrator, cone and impratio, and `noslip_iterations`.
FootScene foot_scene(const mjModel* h, const std::string& foot, int noslip_iterations) {
  const int b = mj_name2id(h, mjOBJ_BODY, foot.c_str()), floor = mj_name2id(h, mjOBJ_GEOM, "floor");
  REQUIRE(b > 0);
  REQUIRE(floor >= 0);
  std::vector<int> sole_geoms;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (int g = 0; g < h->ngeom; ++g) {
    if (h->geom_bodyid[g] != b || (h->geom_contype[g] == 0 && h->geom_conaffinity[g] == 0)) continue;
    sole_geoms.push_back(g);
    // Upright geoms (a box, sole spheres): their extent along the body's axes.
    const Eigen::Vector3d half =
        h->geom_type[g] == mjGEOM_BOX
            ? Eigen::Vector3d(h->geom_size[3 * g], h->geom_size[3 * g + 1], h->geom_size[3 * g + 2])
            : Eigen::Vector3d::Constant(h->geom_size[3 * g]);
    const Eigen::Vector3d at(h->geom_pos[3 * g], h->geom_pos[3 * g + 1], h->geom_pos[3 * g + 2]);
    lo = lo.cwiseMin(at - half), hi = hi.cwiseMax(at + half);
  }
  REQUIRE(!sole_geoms.empty());
  const Eigen::Vector3d com(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), lo.z() + kComAboveSoleM);
  std::string geoms;
  for (int g : sole_geoms) geoms += geom_xml(h, g, -com);
  FootScene out;
  for (int k = 1; k < h->nbody; ++k) out.mass_kg += 0.5 * h->body_mass[k];
  static const char* const kIntegrators[] = {"Euler", "RK4", "implicit"};
  static const char* const kCones[] = {"pyramidal", "elliptic"};
  char head[600];
  std::snprintf(head, sizeof head,
                "<mujoco><option timestep=\"%.17g\" integrator=\"%s\" cone=\"%s\" impratio=\"%.17g\" "
                "noslip_iterations=\"%d\"/>\n<worldbody>\n",
                h->opt.timestep, kIntegrators[h->opt.integrator], kCones[h->opt.cone], h->opt.impratio,
                noslip_iterations);
  const Eigen::Vector3d size(hi.x() - lo.x(), hi.y() - lo.y(), 2 * kComAboveSoleM);
  const Eigen::Vector3d square = size.cwiseProduct(size),
                        inertia =
                            out.mass_kg / 12 *
                            Eigen::Vector3d(square.y() + square.z(), square.x() + square.z(), square.x() + square.y());
  char body[400];
  std::snprintf(body, sizeof body,
                "<body name=\"foot\" pos=\"0 0 %.17g\"><freejoint/>\n"
                "<inertial pos=\"0 0 0\" mass=\"%.17g\" diaginertia=\"%.17g %.17g %.17g\"/>\n",
                kComAboveSoleM + 0.005, out.mass_kg, inertia.x(), inertia.y(), inertia.z());
  const std::string xml = head + geom_xml(h, floor) + body + geoms + "</body></worldbody></mujoco>\n";
  const std::string path = (test_util::temp_dir("noslip") / (foot + ".xml")).string();
  std::FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(xml.c_str(), f);
  std::fclose(f);
  out.m = retarget::load_model(path);
  return out;
}

struct Push {
  double moved_m = 0;  // the foot's horizontal travel under the push
  double slip_m = 0;   // what the certificate's foot-slip measure adds up
};

// The friction coefficient of the foot's contacts with the floor (MuJoCo's
// combination of the two geoms'), settled.
double contact_friction(const mjModel* m) {
  retarget::DataPtr d = retarget::make_data(m);
  for (int k = 0; k < 500; ++k) mj_step(m, d.get());
  REQUIRE(d->ncon > 0);
  return d->contact[0].friction[0];
}

// Settles the foot for 1 s, then pushes it horizontally along `heading`
// (rad) with `cone_share` x mu m g for `seconds`, at the sole's height (a
// force at the COM with the moment that moves it to the sole plane): the
// foot stays flat, friction alone holds it.
Push push_foot(const FootScene& s, double cone_share, double heading, double seconds) {
  const mjModel* m = s.m.get();
  const double mu = contact_friction(m);
  retarget::DataPtr d = retarget::make_data(m);
  for (int k = 0; k < 500; ++k) mj_step(m, d.get());
  const Eigen::Vector2d start(d->qpos[0], d->qpos[1]);
  const double force = cone_share * mu * s.mass_kg * kG;
  sim::FootSlip slip(0.1);
  Push out;
  for (int k = 0; k < static_cast<int>(std::lround(seconds / m->opt.timestep)); ++k) {
    const double fx = force * std::cos(heading), fy = force * std::sin(heading), h = kComAboveSoleM;
    d->xfrc_applied[6] = fx, d->xfrc_applied[7] = fy, d->xfrc_applied[9] = h * fy, d->xfrc_applied[10] = -h * fx;
    mj_step(m, d.get());
    out.slip_m = slip.observe(1, Eigen::Vector2d(d->qpos[0], d->qpos[1]), d->ncon >= 3, true, m->opt.timestep);
  }
  out.moved_m = (Eigen::Vector2d(d->qpos[0], d->qpos[1]) - start).norm();
  return out;
}

// The model's noslip pass removes creep inside the whole friction cone and
// keeps sliding outside it.
void holds_inside_slides_outside(const std::string& scene, const std::string& foot) {
  const retarget::ModelPtr h = retarget::load_model(scene);
  REQUIRE(h->opt.noslip_iterations > 0);
  const FootScene noslip = foot_scene(h.get(), foot, h->opt.noslip_iterations), soft = foot_scene(h.get(), foot, 0);
  const double mu = contact_friction(noslip.m.get());
  // Inside the cone, up to 95 % of it, along an axis and diagonally: the
  // soft contact alone creeps (ginga_h's box millimetres, the G1's sole
  // spheres 0.9 mm at 30 % of the cone), at least 5x what the noslip pass
  // lets the foot move.
  constexpr double kHeldM = 1e-4;
  for (const double share : {0.3, 0.6, 0.95})
    for (const double heading : {0.0, M_PI / 4}) {
      INFO("share of the cone " << share << ", heading " << heading);
      CHECK(push_foot(soft, share, heading, 2).moved_m > 5 * kHeldM);
      const Push held = push_foot(noslip, share, heading, 2);
      CHECK(held.moved_m < kHeldM);
      CHECK(held.slip_m == 0);
    }
  // Outside the cone the foot slides as Coulomb friction says,
  // x = (F / m - mu g) t^2 / 2 (0.3 s: 80-200 mm), along either axis of
  // the foot, and the foot-slip check fails it (a sliding box hops on
  // MuJoCo's contacts, so the flat-foot measure sees part of the path).
  for (const double share : {1.2, 1.5})
    for (const double heading : {0.0, M_PI / 2}) {
      INFO("share of the cone " << share << ", heading " << heading);
      const double expected = 0.5 * (share - 1) * mu * kG * 0.3 * 0.3;
      const Push slid = push_foot(noslip, share, heading, 0.3);
      CHECK(slid.moved_m == Approx(expected).epsilon(0.03));
      CHECK(slid.slip_m > sim::CheckThresholds{}.max_foot_slip_m);
    }
}
}  // namespace

TEST_CASE("ginga_h's noslip pass removes creep inside the whole friction cone and keeps sliding outside it", "[sim]") {
  holds_inside_slides_outside(std::string(GINGA_SOURCE_DIR) + "/scenes/ginga_h_floor.xml", "l_foot");
}

TEST_CASE("The G1's scene runs a noslip pass that holds its own foot inside the whole friction cone", "[sim]") {
  if (!std::filesystem::exists(test_util::shared_data("../robots/unitree_g1/g1.xml"))) {
    WARN("../shared/robots/unitree_g1 absent: the G1 case is skipped");
    return;
  }
  holds_inside_slides_outside(std::string(GINGA_SOURCE_DIR) + "/models/unitree_g1/scene.xml", "left_ankle_roll_link");
}
