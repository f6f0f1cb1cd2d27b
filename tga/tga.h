// ginga's TGA library: motion capture on the TGA-20 body (no MuJoCo here).
//   recording.h     Recording, units, resampling, centroid normalisation
//   bvh.h           BVH read / forward kinematics / write, TGA-20 encoding
//   position_io.h   joint-position CSV and music-to-dance JSON
//   skeleton_map.h  source skeleton -> TGA-20 maps (YAML, built-ins)
//   import.h        any motion file -> TGA-20 at 100 Hz
//   reference_dancer.h  procedural samba and Charleston dancers
//   meter.h         beat lists (files, tempo, estimated from motion), metric grids
//   analysis.h      LDA discrimination, class spheres, the TGA model file
//   glitches.h      tracking glitches (too fast, bones jumping) and their repair
#pragma once
#include "tga/analysis.h"
#include "tga/audio_beats.h"
#include "tga/error.h"
#include "tga/glitches.h"
#include "tga/import.h"
#include "tga/reference_dancer.h"
