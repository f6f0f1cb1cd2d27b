add_library(tga
  error.cc output.cc tga20.cc recording.cc bvh.cc position_io.cc
  skeleton_map.cc rig_proposal.cc import.cc reference_dancer.cc meter.cc analysis.cc spline.cc synthesis.cc
  choreography.cc unit_index.cc choreonet_reference.cc dance_fit.cc model_text.cc evaluation.cc experiment.cc figures.cc audio_beats.cc glitches.cc)
target_include_directories(tga PUBLIC ${PROJECT_SOURCE_DIR})
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET GLOBAL cairo cairo-svg)
pkg_check_modules(AUBIO REQUIRED IMPORTED_TARGET GLOBAL aubio)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET GLOBAL sndfile)  # tests write their own audio
target_link_libraries(tga PUBLIC Eigen3::Eigen PRIVATE yaml-cpp nlohmann_json::nlohmann_json PkgConfig::CAIRO PkgConfig::AUBIO)
target_sources(tga PRIVATE beat_source.cc)
pkg_check_modules(AVUTIL REQUIRED IMPORTED_TARGET libavutil)  # to quiet the mp3 decoder's warnings
target_link_libraries(tga PRIVATE PkgConfig::AVUTIL)
