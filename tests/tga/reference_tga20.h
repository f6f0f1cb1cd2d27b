// A built-in reference dancer as a TGA-20 recording at 100 Hz, with its beats.
#pragma once
#include "tga/reference_dancer.h"
#include "tga/skeleton_map.h"

namespace test_util {

struct ReferenceTga20 {
  tga::ReferenceDance dance;
  tga::Recording rec;
};

inline ReferenceTga20 reference_tga20(tga::DanceStyle style, double seconds) {
  tga::ReferenceDanceSpec spec;
  spec.style = style;
  spec.seconds = seconds;
  ReferenceTga20 r{tga::make_reference_dance(spec), {}};
  r.rec = tga::apply_skeleton_map(tga::bvh_to_recording(r.dance.clip, 0.01, tga::UpAxis::y, 100),
                                  tga::builtin_skeleton_map("tga20"), "ref");
  return r;
}

}  // namespace test_util
