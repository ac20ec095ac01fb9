// Lists as text parameters (comutar/lists.hpp): the documented forms, and errors that say where.
#include "comutar/lists.hpp"

#include <gtest/gtest.h>

namespace comutar {
namespace {

TEST(Lists, NumbersAndPointsInTheDocumentedForms) {
  EXPECT_EQ(*parse_numbers("0.5 1 2.5"), (std::vector<double>{0.5, 1, 2.5}));
  EXPECT_EQ(*parse_numbers("0.5, 1,2.5"), (std::vector<double>{0.5, 1, 2.5}));
  EXPECT_TRUE(parse_numbers("")->empty());
  auto pts = parse_points("-4 -4; 4 -4; 4,4;");
  ASSERT_TRUE(pts.ok()) << pts.error().message();
  ASSERT_EQ(pts->size(), 3u);
  EXPECT_DOUBLE_EQ((*pts)[2].x, 4.0);
  EXPECT_DOUBLE_EQ((*pts)[1].y, -4.0);
  EXPECT_TRUE(parse_points("  ")->empty());
}

TEST(Lists, MalformedListsSayWhere) {
  EXPECT_EQ(parse_numbers("1 two 3").error().message(), "'two' (at character 3) is not a finite number");
  EXPECT_FALSE(parse_numbers("1 nan").ok());
  EXPECT_FALSE(parse_numbers("1e400").ok()) << "overflows a double";
  EXPECT_EQ(parse_points("0 0; 1 2 3").error().message(), "point 2 has 3 numbers, not 2 (\"x y; x y\")");
  EXPECT_EQ(parse_points("0 0; 1 x").error().message(), "point 2: 'x' (at character 4) is not a finite number");
}

}  // namespace
}  // namespace comutar
