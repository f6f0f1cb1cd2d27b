// LowestPoint against what it replaces: mj_kinematics, then geom_bottom_z
// over every floor-colliding geom, compared bit for bit.
#include <catch2/catch.hpp>

#include <cstring>
#include <random>

#include "retarget/floor.h"
#include "sim/lowest_point.h"
#include "sim/tracker.h"
#include "test_util.h"
#include "tga/error.h"

namespace {

double lowest_by_kinematics(const mjModel* m, mjData* d, const std::vector<double>& q) {
  mju_copy(d->qpos, q.data(), m->nq);
  mj_kinematics(m, d);
  double lowest = INFINITY;
  for (int g = 0; g < m->ngeom; ++g)
    if (retarget::collides_with_floor(m, g)) lowest = std::min(lowest, retarget::geom_bottom_z(m, d, g));
  return lowest;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The bodies under the geoms the robot stands on in qpos0 (its feet).
std::vector<int> feet_of(const mjModel* m, mjData* d) {
  mju_copy(d->qpos, m->qpos0, m->nq);
  const std::vector<char> standing = sim::standing_geoms(m, d);
  std::vector<int> feet;
  for (int g = 0; g < m->ngeom; ++g)
    if (standing[static_cast<size_t>(g)]) feet.push_back(m->geom_bodyid[g]);
  return feet;
}

// A pose with every joint drawn: hinges across their range (or +-2 rad),
// the base anywhere within a metre, turned any way (upside down included:
// then the head or a hand is the lowest point).
std::vector<double> random_pose(const mjModel* m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> q(m->qpos0, m->qpos0 + m->nq);
  for (int j = 0; j < m->njnt; ++j) {
    double* x = q.data() + m->jnt_qposadr[j];
    if (m->jnt_type[j] == mjJNT_FREE) {
      for (int k = 0; k < 3; ++k) x[k] += u(rng);
      for (int k = 3; k < 7; ++k) x[k] = u(rng);  // not normalised: mj_kinematics normalises it
    } else if (m->jnt_type[j] == mjJNT_HINGE) {
      const double lo = m->jnt_limited[j] ? m->jnt_range[2 * j] : -2,
                   hi = m->jnt_limited[j] ? m->jnt_range[2 * j + 1] : 2;
      x[0] = lo + (hi - lo) * (0.5 + 0.5 * u(rng));
    }
  }
  return q;
}

void check_robot(const std::string& path, int poses) {
  const retarget::ModelPtr m = retarget::load_model(path);
  const retarget::DataPtr d = retarget::make_data(m.get());
  sim::LowestPoint lowest(m.get(), feet_of(m.get(), d.get()));
  REQUIRE(lowest.partial());  // MuJoCo's own order of operations reproduced
  // Standing, the arms and the head are never placed.
  std::vector<double> q(m->qpos0, m->qpos0 + m->nq);
  CHECK(same_bits(lowest(q.data()), lowest_by_kinematics(m.get(), d.get(), q)));
  CHECK(lowest.placed_bodies() < m->nbody - 4);
  std::mt19937_64 rng(11);
  int mismatches = 0, all_placed = 0;
  for (int i = 0; i < poses; ++i) {
    q = random_pose(m.get(), rng);
    mismatches += !same_bits(lowest(q.data()), lowest_by_kinematics(m.get(), d.get(), q));
    all_placed += lowest.placed_bodies() == m->nbody - 1;
  }
  CHECK(mismatches == 0);
  CHECK(all_placed > 0);  // some poses hang an arm below the feet: the whole robot placed
}

}  // namespace

TEST_CASE("the lowest point placing only the bodies that can hold it equals the whole kinematics'", "[sim]") {
  for (const char* robot : {"ginga_mini", "ginga_h"}) {
    INFO(robot);
    check_robot(std::string(GINGA_SOURCE_DIR) + "/models/" + robot + "/" + robot + ".xml", 2000);
  }
}

TEST_CASE("the lowest point on a robot of mesh geoms (the Unitree G1)", "[sim][g1]") {
  // Its sole spheres collide, its links' meshes do not: the mesh branch of
  // the reach bound is what keeps an arm mesh from being skipped wrongly.
  const std::string g1 = test_util::shared_data("../robots/unitree_g1/g1.xml");
  if (!std::filesystem::exists(g1)) {
    WARN("skipped: " << g1 << " is absent (../shared/robots is not on this machine)");
    return;
  }
  check_robot(g1, 500);
}

TEST_CASE("the lowest point falls back to the whole kinematics where it cannot reproduce them", "[sim]") {
  // A mocap body is placed from mocap_pos, not from qpos: not reproduced,
  // so every pose runs mj_kinematics, and the values are still its.
  const char* xml = R"(<mujoco><worldbody><geom type="plane" size="1 1 0.1"/>
    <body name="base" pos="0 0 0.5"><freejoint/><geom type="box" size="0.1 0.1 0.05"/>
      <body name="foot" pos="0 0 -0.3"><joint type="hinge" axis="0 1 0"/><geom type="box" size="0.08 0.04 0.02"/></body>
    </body>
    <body name="marker" mocap="true" pos="0.3 0 -0.2"><geom type="sphere" size="0.05"/></body>
    </worldbody></mujoco>)";
  const auto dir = test_util::temp_dir("lowest-point-mocap");
  tga::write_file_atomic((dir / "mocap.xml").string(), xml);
  const retarget::ModelPtr m = retarget::load_model((dir / "mocap.xml").string());
  std::filesystem::remove_all(dir);
  const retarget::DataPtr d = retarget::make_data(m.get());
  sim::LowestPoint lowest(m.get(), {mj_name2id(m.get(), mjOBJ_BODY, "foot")});
  std::mt19937_64 rng(5);
  int mismatches = 0;
  for (int i = 0; i < 200; ++i) {
    const std::vector<double> q = random_pose(m.get(), rng);
    mismatches += !same_bits(lowest(q.data()), lowest_by_kinematics(m.get(), d.get(), q));
  }
  CHECK(mismatches == 0);
  CHECK(lowest(m->qpos0) == Approx(-0.25));  // the mocap sphere's bottom, below the feet
}

TEST_CASE("the lowest point with a slide joint, a ball joint and a floating arm", "[sim]") {
  // A slide's reach is unbounded: its subtree is always placed; a ball joint
  // swings its anchor like a hinge.
  const char* xml = R"(<mujoco><worldbody><geom type="plane" size="1 1 0.1"/>
    <body name="base" pos="0 0 0.5"><freejoint/><geom type="box" size="0.1 0.1 0.05"/>
      <body name="leg" pos="0 0 -0.1"><joint type="hinge" axis="0 1 0" pos="0 0 0.02"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.3" size="0.03"/>
        <body name="foot" pos="0 0 -0.35"><joint type="ball"/><geom type="box" size="0.08 0.04 0.02"/></body>
      </body>
      <body name="arm" pos="0.1 0 0.1"><joint type="slide" axis="0 0 1"/>
        <geom type="sphere" size="0.04"/>
        <body name="hand" pos="0.1 0 0"><joint type="ball" pos="0.01 0 0"/><geom type="ellipsoid" size="0.02 0.03 0.05"/></body>
      </body>
    </body></worldbody></mujoco>)";
  const auto dir = test_util::temp_dir("lowest-point");
  tga::write_file_atomic((dir / "slide.xml").string(), xml);
  const retarget::ModelPtr m = retarget::load_model((dir / "slide.xml").string());
  std::filesystem::remove_all(dir);
  const retarget::DataPtr d = retarget::make_data(m.get());
  const int foot = mj_name2id(m.get(), mjOBJ_BODY, "foot");
  sim::LowestPoint lowest(m.get(), {foot});
  REQUIRE(lowest.partial());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  int mismatches = 0;
  for (int i = 0; i < 2000; ++i) {
    std::vector<double> q = random_pose(m.get(), rng);
    for (int j = 0; j < m->njnt; ++j)
      if (m->jnt_type[j] == mjJNT_SLIDE)
        q[static_cast<size_t>(m->jnt_qposadr[j])] = 2 * u(rng);
      else if (m->jnt_type[j] == mjJNT_BALL) {
        double* x = q.data() + m->jnt_qposadr[j];
        for (int k = 0; k < 4; ++k) x[k] = u(rng);
      }
    mismatches += !same_bits(lowest(q.data()), lowest_by_kinematics(m.get(), d.get(), q));
    CHECK(lowest.placed_bodies() >= m->nbody - 2);  // the slide's arm is always placed
  }
  CHECK(mismatches == 0);
}
