// A skeleton map proposed from a BVH hierarchy, for rigs that no built-in
// map fits (other namings, or a rig that lacks only toes or fingers).
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "tga/bvh.h"
#include "tga/skeleton_map.h"

namespace tga {

// +1 left, -1 right, 0 when a joint's name names no side. Reads the common
// namings: whole words (LeftUpLeg, HipLeft, Character1_LeftArm), one-letter
// tokens (L_Hip, Hand_L, LHipJoint, Bip01_L_Thigh) and one-letter prefixes
// on a body part (Daz/Poser lThigh, rShin, CMU lhand, rcollar); a namespace
// prefix ("mixamorig:") is ignored.
int name_side(std::string_view joint_name);

struct RigProposal {
  SkeletonMap map;                 // name "proposed"; every TGA-20 joint set
  std::vector<std::string> notes;  // guesses to review: sides from geometry, added toe or hand tip
};

// The map read from the kinematic tree in its rest pose (the OFFSETs, in
// file axes with `up` as the up axis), not from names alone:
// - the pelvis (root) is the first joint from the root where two long
//   branches part; the branch reaching highest is the torso, the two
//   reaching lowest (after one more parting, as Daz's pelvis has) the legs;
// - up the torso, the first joint where two long branches part is the
//   chest: its two branches reaching furthest sideways are the arms, the
//   one reaching highest the neck and head;
// - in each limb the elbow or knee is the joint its name says (Elbow,
//   Knee, Shin, ForeArm, LowerLeg, Mixamo's Leg...), else the two longest
//   consecutive bones (of those within 10% of the longest pair, the most
//   distal) are thigh and shin or upper arm and forearm; twist/roll joints
//   and joints at their parent's place are passed over; the toe is the
//   next point after the ankle and the hand tip the end of the hand's
//   longest chain (a joint or End Site), else a point added in the foot's
//   or hand's frame (forward 0.35 shin, or on along the wrist's OFFSET by
//   0.7 of it), said in a note;
// - left and right from the names (name_side, summed over the limb's
//   joints), else from the feet's direction (left = up x forward), else +x
//   is taken as left; each said in a note.
// Otherwise an InputError that says what was not found and lists every
// TGA-20 joint it could not place.
// When the OFFSETs show no standing body (Bandai's local frames), frame 0's
// pose is read instead, said in a note.
RigProposal propose_skeleton_map(const BvhClip& clip, UpAxis up, const std::string& file);

}  // namespace tga
