// parse_json_input names where a number overflows, in objects and arrays; read_input_file takes
// only regular files up to its limit.
#include "model/input_file.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>

namespace comutar {
namespace {

TEST(InputFile, ANumberThatOverflowsIsAnErrorAtItsPath) {
  auto r = parse_json_input(R"({"robots": [{"pose": [0, 1]}, {"pose": [2, 3, -1e999]}]})");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message(), "/robots/1/pose/2: the number -1e999 does not fit a double");
  auto top = parse_json_input("1e400");
  ASSERT_FALSE(top.ok());
  EXPECT_EQ(top.error().message(), "/: the number 1e400 does not fit a double");
}

TEST(InputFile, MalformedJsonSaysWhereAndGoodJsonParses) {
  auto bad = parse_json_input(R"({"a": [1, 2,]})");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message().rfind("/: malformed JSON: ", 0), 0u) << bad.error().message();
  auto good = parse_json_input(R"({"a": [1.5e300, -2]})");
  ASSERT_TRUE(good.ok()) << good.error().message();
  EXPECT_DOUBLE_EQ((*good)["a"][0].get<double>(), 1.5e300);
}

TEST(InputFile, OnlyRegularFilesUpToTheLimit) {
  const auto dir = std::filesystem::temp_directory_path() / ("comutar_input_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "small.json") << R"({"ok": true})";
  std::ofstream(dir / "big.json") << std::string(2048, ' ');
  auto small = read_input_file(dir / "small.json", 1024);
  ASSERT_TRUE(small.ok()) << small.error().message();
  EXPECT_EQ(*small, R"({"ok": true})");
  auto big = read_input_file(dir / "big.json", 1024);
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.error().message().find("big.json is 2048 bytes; an input file may have 1024 at most"), std::string::npos);
  auto folder = read_input_file(dir);
  ASSERT_FALSE(folder.ok());
  EXPECT_NE(folder.error().message().find("is a directory, not a regular file"), std::string::npos);
  auto missing = read_input_file(dir / "missing.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code(), ErrorCode::kNotFound);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace comutar
