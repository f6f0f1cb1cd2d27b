#include "tga/enum_names.h"

#include <catch2/catch.hpp>

namespace {

enum class Colour { red, green, blue };
constexpr tga::EnumNames<Colour, 3> kColourNames{
    {{{Colour::red, "red"}, {Colour::green, "Green"}, {Colour::blue, "blue"}}}};

}  // namespace

TEST_CASE("EnumNames: every name parses back to its value, and only the exact names parse") {
  for (Colour c : {Colour::red, Colour::green, Colour::blue}) CHECK(kColourNames.parse(kColourNames.name(c)) == c);
  CHECK(std::string(kColourNames.name(Colour::green)) == "Green");
  CHECK_FALSE(kColourNames.parse("green"));  // case-sensitive, as MuJoCo's "RK4"/"Newton"
  CHECK_FALSE(kColourNames.parse("1"));      // never the enum's number
  CHECK_FALSE(kColourNames.parse(""));
  CHECK(kColourNames.list() == "red, Green, blue");
  CHECK(kColourNames.names() == std::vector<std::string>{"red", "Green", "blue"});
}
