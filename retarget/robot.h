// A robot for ginga: its MJCF loaded by MuJoCo (the immutable mjModel), the
// TGA-20 landmarks on it and its morphology: segment lengths in the stand
// pose, the joints of every chain with their limits, the actuator order.
#pragma once
#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "tga/tga20.h"

namespace retarget {

using tga::Vec3;

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// Loads an MJCF; tga::InputError with MuJoCo's message otherwise.
ModelPtr load_model(const std::string& path);
DataPtr make_data(const mjModel* m);

// A TGA-20 joint on the robot: a site, or a point fixed in a body's frame.
struct Landmark {
  int body = -1;
  int site = -1;
  Vec3 offset = Vec3::Zero();
  bool mapped() const { return body >= 0 || site >= 0; }
};

// The landmark map (YAML): `robot: NAME`, `landmarks:` with every TGA-20
// joint name -> {site: NAME} or {body: NAME, offset: [x, y, z]}.
struct LandmarkMap {
  std::string robot;
  std::string source;  // the file it was read from
  std::array<Landmark, tga::kTga20JointCount> landmarks;
};
// complete: all 20 landmarks or an error naming every one missing; partial:
// missing ones stay unmapped (what `ginga robot inspect --map` reports).
enum class MapCoverage { complete, partial };
LandmarkMap parse_landmark_map(const std::string& yaml_text, const std::string& source, const mjModel* m,
                               MapCoverage coverage = MapCoverage::complete);
LandmarkMap load_landmark_map(const std::string& path, const mjModel* m, MapCoverage coverage = MapCoverage::complete);
// The map a robot uses when none is given: tga_map.yaml beside its MJCF
// (empty when there is none).
std::string map_beside(const std::string& robot_path);
// TGA-20 joints the map gives no site or body.
std::vector<int> unmapped_landmarks(const LandmarkMap& map);
// "left_shoulder, left_elbow, ..." for a list of TGA-20 joints.
std::string landmark_names(const std::vector<int>& joints);

// World position of a point fixed in a body's frame (after mj_kinematics).
Vec3 body_point(const mjData* d, int body, const Vec3& offset);
// World position of a landmark in the state `d` (after mj_kinematics).
Vec3 landmark_position(const mjModel* m, const mjData* d, const Landmark& l);
// Body the landmark moves with.
inline int landmark_body(const mjModel* m, const Landmark& l) { return l.site >= 0 ? m->site_bodyid[l.site] : l.body; }

struct JointInfo {
  int id = -1;
  std::string name;
  int type = mjJNT_HINGE;
  int qpos = 0, dof = 0;        // addresses
  double lower = 0, upper = 0;  // radians (hinge) or metres (slide); ball/free unlimited
  int actuator = -1;            // first actuator driving it, -1 if none
};

// One chain of TGA-20 landmarks (as in synthesis: spine, legs, head, arms)
// and the robot joints between its anchor and its end.
struct Chain {
  std::string name;
  std::vector<int> landmarks;  // TGA-20 joints along the chain
  std::vector<int> joints;     // indices into Morphology::joints
  int dofs = 0;
};

struct Morphology {
  std::string path;
  std::string name;
  int root_body = -1;                                           // the floating base (body with the free joint)
  int free_joint = -1;                                          // -1 for a fixed-base model
  std::vector<double> stand_qpos;                               // keyframe "stand", else qpos0
  std::array<Vec3, tga::kTga20JointCount> stand_landmarks;      // world, stand pose
  std::array<double, tga::kTga20JointCount> segment_lengths{};  // [j]: parent(j) -> j in the stand pose
  std::vector<JointInfo> joints;                                // every joint but the free one, in model order
  std::vector<Chain> chains;
  std::vector<int> actuator_joints;  // per actuator, index into joints
};

// The robot as the retargeting sees it, split as MuJoCo splits mjModel
// from mjData: the immutable description -- MuJoCo's model, the morphology
// read off it, the landmark map -- shared by every run and thread (its
// states are Configurations, configuration.h).
struct RobotModel {
  const mjModel* m;
  const Morphology& morphology;
  const LandmarkMap& map;

  const Landmark& landmark(int j) const { return map.landmarks[static_cast<size_t>(j)]; }
};

// The free joint (floating base), -1 if none.
int free_joint_of(const mjModel* m);
// qpos address of every quaternion (free joints' orientation, ball joints).
std::vector<int> quaternion_qpos(const mjModel* m);
// A body's name, "body N" when it has none.
std::string body_name(const mjModel* m, int body);
// The deepest body both are in (0: the world).
int common_ancestor(const mjModel* m, int a, int b);
// The stand pose: keyframe "stand", else the model's reference pose qpos0.
std::vector<double> stand_qpos(const mjModel* m);

// Throws tga::InputError for joints without limits, landmarks that do not
// move with the robot, or a degenerate map (landmark_map_problems).
Morphology describe_robot(const mjModel* m, const LandmarkMap& map, const std::string& path);

// What makes a map unusable for a TGA-20 skeleton, one line each (empty:
// none): a bone of zero length (two landmarks at one point), a limb landmark
// that no joint of its own moves relative to the limb's anchor (arm
// landmarks parked on the pelvis), a body shared by a left and a right limb.
std::vector<std::string> landmark_map_problems(const RobotModel& robot);

}  // namespace retarget
