#include <catch2/catch.hpp>

#include "tga/recording.h"

using namespace tga;

TEST_CASE("Centroid normalisation keeps the centroid path", "[recording]") {
  Recording r;
  r.joint_names = {"a", "b", "c"};
  r.positions = {Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(0, 3, 3), Vec3(1, 1, 1), Vec3(1, 1, 2), Vec3(1, 1, 3)};
  const auto n = normalize_to_centroid(r);
  REQUIRE(n.centroid_path.size() == 2);
  CHECK(n.centroid_path[0].isApprox(Vec3(1, 1, 1)));
  CHECK(n.centroid_path[1].isApprox(Vec3(1, 1, 2)));
  for (int f = 0; f < 2; ++f) {
    Vec3 sum = Vec3::Zero();
    for (int j = 0; j < 3; ++j) {
      sum += n.relative.at(f, j);
      CHECK((n.relative.at(f, j) + n.centroid_path[static_cast<size_t>(f)] - r.at(f, j)).norm() < 1e-12);
    }
    CHECK(sum.norm() < 1e-12);
  }
}

TEST_CASE("Length units parse and are guessed from standing height", "[recording]") {
  CHECK(parse_length_unit("cmu") == LengthUnit::cmu);
  CHECK_FALSE(parse_length_unit("ft").has_value());
  CHECK(metres_per_unit(LengthUnit::in) == 0.0254);
  CHECK(guess_length_unit(1.75) == LengthUnit::m);
  CHECK(guess_length_unit(168) == LengthUnit::cm);
  CHECK(guess_length_unit(1700) == LengthUnit::mm);
  CHECK(guess_length_unit(66) == LengthUnit::in);
  CHECK(guess_length_unit(23) == LengthUnit::cmu);  // CMU's 1.3 m subjects
}

TEST_CASE("Standing height is the 90th percentile of the vertical extent", "[recording]") {
  Recording r;
  r.joint_names = {"foot", "head", "hand"};
  for (int f = 0; f < 100; ++f) {
    const double h = f < 95 ? 1.7 : 1.0;  // a few crouched frames do not matter
    r.positions.insert(r.positions.end(), {Vec3(0, 0, 0), Vec3(0, 0, h), Vec3(0, 0, 2.2)});
  }
  CHECK(standing_height(r) == Approx(2.2));
  CHECK(standing_height(r, {false, false, true}) == Approx(1.7));
}
