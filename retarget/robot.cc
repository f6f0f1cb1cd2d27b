#include "retarget/robot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <mutex>

#include "tga/error.h"
#include "tga/limits.h"
#include "tga/yaml_util.h"

namespace retarget {

namespace {

// MuJoCo accepts "nan" in an MJCF number: a body, joint, geom or actuator
// with a non-finite value gives null torques downstream, so it is refused
// here, named.
void require_finite_model(const mjModel* m, const std::string& path) {
  struct Field {
    const char* name;
    const mjtNum* values;
    int count, width;
    mjtObj obj;
  };
  const Field fields[] = {
      {"pos", m->body_pos, m->nbody, 3, mjOBJ_BODY},
      {"quat", m->body_quat, m->nbody, 4, mjOBJ_BODY},
      {"mass", m->body_mass, m->nbody, 1, mjOBJ_BODY},
      {"inertia", m->body_inertia, m->nbody, 3, mjOBJ_BODY},
      {"ipos", m->body_ipos, m->nbody, 3, mjOBJ_BODY},
      {"pos", m->jnt_pos, m->njnt, 3, mjOBJ_JOINT},
      {"axis", m->jnt_axis, m->njnt, 3, mjOBJ_JOINT},
      {"range", m->jnt_range, m->njnt, 2, mjOBJ_JOINT},
      {"pos", m->geom_pos, m->ngeom, 3, mjOBJ_GEOM},
      {"size", m->geom_size, m->ngeom, 3, mjOBJ_GEOM},
      {"pos", m->site_pos, m->nsite, 3, mjOBJ_SITE},
      {"gear", m->actuator_gear, m->nu, 6, mjOBJ_ACTUATOR},
      {"ctrlrange", m->actuator_ctrlrange, m->nu, 2, mjOBJ_ACTUATOR},
      {"forcerange", m->actuator_forcerange, m->nu, 2, mjOBJ_ACTUATOR},
      {"qpos0", m->qpos0, 1, m->nq, mjOBJ_UNKNOWN},
      {"armature", m->dof_armature, m->nv, 1, mjOBJ_DOF},
      {"damping", m->dof_damping, m->nv, 1, mjOBJ_DOF},
  };
  for (const Field& f : fields)
    for (int i = 0; i < f.count; ++i)
      for (int k = 0; k < f.width; ++k)
        if (!std::isfinite(f.values[static_cast<size_t>(i) * static_cast<size_t>(f.width) + static_cast<size_t>(k)])) {
          const char* n = f.obj == mjOBJ_UNKNOWN ? nullptr : mj_id2name(m, f.obj, i);
          const std::string what = f.obj == mjOBJ_UNKNOWN ? std::string("model")
                                                          : std::string(mju_type2Str(f.obj)) + " " +
                                                                (n ? "'" + std::string(n) + "'" : std::to_string(i));
          throw tga::InputError(path, 0, what + ": field '" + f.name + "' is not a finite number");
        }
}

}  // namespace

ModelPtr load_model(const std::string& path) {
  // MuJoCo's XML parser keeps global state: one load at a time (sweeps load
  // from several threads).
  static std::mutex parser;
  const std::lock_guard<std::mutex> lock(parser);
  char err[1024] = "";
  // MuJoCo 2.2 reads "nan" in a number as 0 (the whole attribute) with only
  // a warning: a robot other than the file says. Its warning is caught here.
  static bool saw_nan;
  static void (*previous)(const char*);
  saw_nan = false;
  previous = mju_user_warning;
  mju_user_warning = [](const char* text) {
    if (std::strstr(text, "NaN"))
      saw_nan = true;
    else if (previous)
      previous(text);
  };
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  mju_user_warning = previous;
  if (m && saw_nan) {
    mj_deleteModel(m);
    throw tga::InputError(path, 0,
                          "a number is NaN (in a body, joint, geom or actuator attribute): give finite numbers");
  }
  if (!m) {
    std::string msg = err;
    for (char& c : msg)
      if (c == '\n') c = ' ';
    throw tga::InputError(path, 0, "MuJoCo cannot load it: " + msg);
  }
  ModelPtr model(m);
  require_finite_model(model.get(), path);
  return model;
}

DataPtr make_data(const mjModel* m) { return DataPtr(mj_makeData(m)); }

int free_joint_of(const mjModel* m) {
  for (int j = 0; j < m->njnt; ++j)
    if (m->jnt_type[j] == mjJNT_FREE) return j;
  return -1;
}

std::vector<int> quaternion_qpos(const mjModel* m) {
  std::vector<int> out;
  for (int j = 0; j < m->njnt; ++j)
    if (m->jnt_type[j] == mjJNT_FREE || m->jnt_type[j] == mjJNT_BALL)
      out.push_back(m->jnt_qposadr[j] + (m->jnt_type[j] == mjJNT_FREE ? 3 : 0));
  return out;
}

std::string body_name(const mjModel* m, int b) {
  const char* n = mj_id2name(m, mjOBJ_BODY, b);
  return n ? n : "body " + std::to_string(b);
}

namespace {

LandmarkMap read_landmark_fields(const std::string& text, const std::string& src, const mjModel* m,
                                 MapCoverage coverage) {
  const YAML::Node root = tga::load_yaml(text, src);
  if (!root.IsMap() || !root["landmarks"] || !root["landmarks"].IsMap())
    throw tga::InputError(src, 0, "expected 'robot' and a map 'landmarks' of TGA-20 joints");
  LandmarkMap map;
  map.source = src;
  map.robot = root["robot"] && root["robot"].IsScalar() ? root["robot"].Scalar() : "";
  for (const auto& kv : root["landmarks"]) {
    const std::string key = kv.first.Scalar();
    const int j = tga::tga20_index(key);
    if (j < 0) throw tga::InputError(src, tga::yaml_line(kv.first), "'" + key + "' is not a TGA-20 joint name");
    const YAML::Node& v = kv.second;
    const std::string field = "landmarks." + key;
    Landmark& l = map.landmarks[static_cast<size_t>(j)];
    if (!v.IsMap() || (!v["site"] && !v["body"]))
      throw tga::InputError(src, tga::yaml_line(v),
                            field + ": expected {site: NAME} or {body: NAME, offset: [x, y, z]}");
    if (v["site"]) {
      const std::string name = v["site"].Scalar();
      l.site = mj_name2id(m, mjOBJ_SITE, name.c_str());
      if (l.site < 0) throw tga::InputError(src, tga::yaml_line(v), field + ": the model has no site '" + name + "'");
    } else {
      const std::string name = v["body"].Scalar();
      l.body = mj_name2id(m, mjOBJ_BODY, name.c_str());
      if (l.body < 0) throw tga::InputError(src, tga::yaml_line(v), field + ": the model has no body '" + name + "'");
    }
    if (const YAML::Node o = v["offset"]) {
      if (!o.IsSequence() || o.size() != 3)
        throw tga::InputError(src, tga::yaml_line(o), field + ".offset: expected [x, y, z]");
      for (int k = 0; k < 3; ++k) {
        try {
          l.offset[k] = o[static_cast<size_t>(k)].as<double>();
        } catch (const YAML::Exception&) {
          throw tga::InputError(src, tga::yaml_line(o), field + ".offset: expected numbers");
        }
        // yaml-cpp reads .nan and .inf as numbers: a landmark must be a point.
        if (!std::isfinite(l.offset[k]))
          throw tga::InputError(src, tga::yaml_line(o), field + ".offset: not a finite number");
        tga::limits::require_length_m(l.offset[k], src, tga::yaml_line(o), field + ".offset");
      }
      if (l.site >= 0)
        throw tga::InputError(src, tga::yaml_line(o), field + ": an offset goes with a body, not a site");
    }
  }
  const std::vector<int> missing = unmapped_landmarks(map);
  if (coverage == MapCoverage::partial || missing.empty()) return map;
  const int line = tga::yaml_line(root["landmarks"]);
  if (missing.size() == 1)
    throw tga::InputError(src, line,
                          "landmark '" + std::string(tga::tga20_name(missing[0])) +
                              "' is not mapped (all 20 TGA-20 joints are required)");
  throw tga::InputError(src, line,
                        "the map gives no site or body for " + std::to_string(missing.size()) +
                            " TGA-20 landmarks: " + landmark_names(missing) +
                            "; all 20 are required (a robot that lacks them cannot dance a TGA-20 model: `ginga robot "
                            "inspect ROBOT` lists what it has)");
}

}  // namespace

LandmarkMap parse_landmark_map(const std::string& text, const std::string& src, const mjModel* m,
                               MapCoverage coverage) {
  return tga::with_yaml_errors(src, [&] { return read_landmark_fields(text, src, m, coverage); });
}

std::vector<int> unmapped_landmarks(const LandmarkMap& map) {
  std::vector<int> out;
  for (int j = 0; j < tga::kTga20JointCount; ++j)
    if (!map.landmarks[static_cast<size_t>(j)].mapped()) out.push_back(j);
  return out;
}

std::string landmark_names(const std::vector<int>& joints) {
  std::string out;
  for (int j : joints) out += (out.empty() ? "" : ", ") + std::string(tga::tga20_name(j));
  return out;
}

std::string map_beside(const std::string& robot_path) {
  const std::filesystem::path map = std::filesystem::path(robot_path).parent_path() / "tga_map.yaml";
  return std::filesystem::exists(map) ? map.string() : "";
}

LandmarkMap load_landmark_map(const std::string& path, const mjModel* m, MapCoverage coverage) {
  return parse_landmark_map(tga::read_file(path), path, m, coverage);
}

Vec3 body_point(const mjData* d, int body, const Vec3& o) {
  const double* x = d->xpos + 3 * body;
  const double* r = d->xmat + 9 * body;
  return Vec3(x[0] + r[0] * o.x() + r[1] * o.y() + r[2] * o.z(), x[1] + r[3] * o.x() + r[4] * o.y() + r[5] * o.z(),
              x[2] + r[6] * o.x() + r[7] * o.y() + r[8] * o.z());
}

Vec3 landmark_position(const mjModel*, const mjData* d, const Landmark& l) {
  if (l.site >= 0) return Vec3(d->site_xpos[3 * l.site], d->site_xpos[3 * l.site + 1], d->site_xpos[3 * l.site + 2]);
  return body_point(d, l.body, l.offset);
}

std::vector<double> stand_qpos(const mjModel* m) {
  const int key = mj_name2id(m, mjOBJ_KEY, "stand");
  const double* q = key >= 0 ? m->key_qpos + key * m->nq : m->qpos0;
  return std::vector<double>(q, q + m->nq);
}

namespace {

// Does a joint (not the floating base) sit on the tree path from `upper`
// (exclusive) down to `lower` (inclusive)?
bool joint_between(const mjModel* m, int upper, int lower) {
  for (int b = lower; b > 0 && b != upper; b = m->body_parentid[b])
    for (int j = m->body_jntadr[b]; j >= 0 && j < m->body_jntadr[b] + m->body_jntnum[b]; ++j)
      if (m->jnt_type[j] != mjJNT_FREE) return true;
  return false;
}

}  // namespace

int common_ancestor(const mjModel* m, int a, int b) {
  for (int x = a;; x = m->body_parentid[x]) {
    for (int y = b;; y = m->body_parentid[y]) {
      if (x == y) return x;
      if (y == 0) break;
    }
    if (x == 0) return 0;
  }
}

std::vector<std::string> landmark_map_problems(const RobotModel& robot) {
  using namespace tga;
  const mjModel* m = robot.m;
  const Morphology& mo = robot.morphology;
  const LandmarkMap& map = robot.map;
  std::vector<std::string> out;
  auto name = [](int j) { return "'" + std::string(tga20_name(j)) + "'"; };
  auto body_of = [&](int j) { return landmark_body(m, map.landmarks[static_cast<size_t>(j)]); };
  char buf[200];
  for (int j = 1; j < kTga20JointCount; ++j)
    if (mo.segment_lengths[static_cast<size_t>(j)] < 1e-3) {
      std::snprintf(buf, sizeof buf,
                    "%s and %s are at the same point (%.1f mm apart): every TGA-20 bone needs a length",
                    name(j).c_str(), name(tga20_parent(j)).c_str(), 1000 * mo.segment_lengths[static_cast<size_t>(j)]);
      out.emplace_back(buf);
    }
  // A limb's knee/elbow, ankle/wrist and toe/finger must each be moved by a
  // joint that does not also move the limb's anchor (root or neck).
  const std::vector<int> limbs[4] = {{kLeftKnee, kLeftAnkle, kLeftToe},
                                     {kRightKnee, kRightAnkle, kRightToe},
                                     {kLeftElbow, kLeftWrist, kLeftFinger},
                                     {kRightElbow, kRightWrist, kRightFinger}};
  const char* limb_names[4] = {"left leg", "right leg", "left arm", "right arm"};
  for (int i = 0; i < 4; ++i) {
    const int anchor = i < 2 ? kRoot : kNeck;
    std::vector<int> still;
    for (int j : limbs[i])
      if (!joint_between(m, common_ancestor(m, body_of(anchor), body_of(j)), body_of(j))) still.push_back(j);
    if (!still.empty())
      out.push_back(std::string(limb_names[i]) + ": no joint of its own moves " + landmark_names(still) +
                    " (on body '" + body_name(m, body_of(still[0])) + "') relative to " + name(anchor) + " (on '" +
                    body_name(m, body_of(anchor)) + "'): a TGA-20 limb needs a chain of joints");
  }
  // Left and right limbs on one body: one limb mapped twice.
  for (int pair = 0; pair < 2; ++pair) {
    const int first = pair == 0 ? kLeftHip : kLeftShoulder, other = pair == 0 ? kRightHip : kRightShoulder;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        if (body_of(first + a) == body_of(other + b) && body_of(first + a) != body_of(pair == 0 ? kRoot : kNeck)) {
          out.push_back(name(first + a) + " and " + name(other + b) + " are both on body '" +
                        body_name(m, body_of(first + a)) + "': the left and right " + (pair == 0 ? "legs" : "arms") +
                        " need bodies of their own");
          a = b = 4;
        }
  }
  return out;
}

Morphology describe_robot(const mjModel* m, const LandmarkMap& map, const std::string& path) {
  Morphology mo;
  mo.path = path;
  mo.name = map.robot;
  // Joints: the free one is the floating base; all others need limits.
  std::vector<int> index_of(static_cast<size_t>(m->njnt), -1);
  for (int j = 0; j < m->njnt; ++j) {
    const char* name = mj_id2name(m, mjOBJ_JOINT, j);
    if (m->jnt_type[j] == mjJNT_FREE) {
      if (mo.free_joint >= 0) throw tga::InputError(path, 0, "more than one free joint: ginga drives one robot");
      mo.free_joint = j;
      mo.root_body = m->jnt_bodyid[j];
      continue;
    }
    JointInfo info;
    info.id = j;
    info.name = name ? name : "joint" + std::to_string(j);
    info.type = m->jnt_type[j];
    info.qpos = m->jnt_qposadr[j];
    info.dof = m->jnt_dofadr[j];
    if (info.type == mjJNT_HINGE || info.type == mjJNT_SLIDE) {
      if (!m->jnt_limited[j])
        throw tga::InputError(path, 0,
                              "joint '" + info.name +
                                  "' has no range: ginga needs the limits of every hinge and slide joint "
                                  "(limited=\"true\" range=\"...\")");
      info.lower = m->jnt_range[2 * j];
      info.upper = m->jnt_range[2 * j + 1];
    }
    index_of[static_cast<size_t>(j)] = static_cast<int>(mo.joints.size());
    mo.joints.push_back(info);
  }
  if (mo.root_body < 0) mo.root_body = 1;
  for (int a = 0; a < m->nu; ++a) {
    const int j = m->actuator_trntype[a] == mjTRN_JOINT ? m->actuator_trnid[2 * a] : -1;
    const int k = j >= 0 ? index_of[static_cast<size_t>(j)] : -1;
    mo.actuator_joints.push_back(k);
    if (k >= 0 && mo.joints[static_cast<size_t>(k)].actuator < 0) mo.joints[static_cast<size_t>(k)].actuator = a;
  }
  mo.stand_qpos = stand_qpos(m);
  if (const std::vector<int> missing = unmapped_landmarks(map); !missing.empty())
    throw tga::InputError(map.source.empty() ? path : map.source, 0,
                          "no site or body for the TGA-20 landmarks " + landmark_names(missing));
  DataPtr d = make_data(m);
  mju_copy(d->qpos, mo.stand_qpos.data(), m->nq);
  mj_kinematics(m, d.get());
  for (int j = 0; j < tga::kTga20JointCount; ++j) {
    const Landmark& l = map.landmarks[static_cast<size_t>(j)];
    if (landmark_body(m, l) <= 0)
      throw tga::InputError(
          path, 0,
          "landmark '" + std::string(tga::tga20_name(j)) + "' is on the world body: it must move with the robot");
    mo.stand_landmarks[static_cast<size_t>(j)] = landmark_position(m, d.get(), l);
  }
  for (int j = 1; j < tga::kTga20JointCount; ++j)
    mo.segment_lengths[static_cast<size_t>(j)] =
        (mo.stand_landmarks[static_cast<size_t>(j)] - mo.stand_landmarks[static_cast<size_t>(tga::tga20_parent(j))])
            .norm();
  // Chain joints: those on the tree path between the anchor's body and the
  // end landmark's body (through their common ancestor: MuJoCo's humanoid
  // hangs the pelvis below the torso).
  auto ancestors = [&](int b) {
    std::vector<int> out;
    for (; b > 0; b = m->body_parentid[b]) out.push_back(b);
    return out;
  };
  auto path_joints = [&](int from_body, int to_body) {
    const std::vector<int> a = ancestors(from_body), b = ancestors(to_body);
    std::vector<int> out;
    auto add = [&](int body) {
      for (int j = m->body_jntadr[body]; j >= 0 && j < m->body_jntadr[body] + m->body_jntnum[body]; ++j)
        if (index_of[static_cast<size_t>(j)] >= 0) out.push_back(index_of[static_cast<size_t>(j)]);
    };
    for (int x : a)
      if (std::find(b.begin(), b.end(), x) == b.end()) add(x);
    for (int x : b)
      if (std::find(a.begin(), a.end(), x) == a.end()) add(x);
    std::sort(out.begin(), out.end());
    return out;
  };
  for (const auto& tc : tga::tga20_chains()) {
    const std::vector<int>& marks = tc.joints;
    Chain c;
    c.name = std::string(tc.name);
    c.landmarks = marks;
    c.joints = path_joints(landmark_body(m, map.landmarks[static_cast<size_t>(marks.front())]),
                           landmark_body(m, map.landmarks[static_cast<size_t>(marks.back())]));
    for (int k : c.joints) {
      const int t = mo.joints[static_cast<size_t>(k)].type;
      c.dofs += t == mjJNT_BALL ? 3 : 1;
    }
    mo.chains.push_back(c);
  }
  const std::vector<std::string> problems = landmark_map_problems({m, mo, map});
  if (!problems.empty()) {
    std::string msg = "degenerate landmark map (" + path + "): ";
    for (size_t i = 0; i < problems.size(); ++i) msg += (i ? "; " : "") + problems[i];
    throw tga::InputError(map.source.empty() ? path : map.source, 0, msg);
  }
  return mo;
}

}  // namespace retarget
