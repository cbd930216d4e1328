/// @file
/// @brief JSON helpers: parse errors with line/column, typed getters, atomic save.
#include "gears/io/json.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "io_test_util.hpp"

using namespace gears;
using gears::test::error_of;
using gears::test::ScratchDir;
using nlohmann::json;

TEST(Json, LoadSaveRoundTripAndParseErrors) {
  ScratchDir dir;
  const std::string path = dir.file("c.json");
  const json j = {{"train", {{"lr", 5e-4}, {"epochs", 500}}}, {"name", "paper"}};
  save_json(path, j);
  EXPECT_EQ(load_json(path), j);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp-" + std::to_string(::getpid())));

  gears::test::write_text(dir.file("bad.json"), "{\n  \"a\": 1,\n  \"b\": [1, 2,,]\n}\n");
  const std::string msg = error_of([&] { load_json(dir.file("bad.json")); });
  EXPECT_NE(msg.find("bad.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("[json.exception"), std::string::npos) << msg;
  EXPECT_NE(error_of([&] { load_json(dir.file("none.json")); }).find("none.json"),
            std::string::npos);
}

TEST(Json, TypedGettersReportKeyPathAndType) {
  const json j = json::parse(R"({"train": {"lr": 0.0005, "epochs": 500, "name": "x",
      "dims": [64, 128], "flag": true, "big": 5000000000, "neg": -1, "half": 2.5},
      "list": [1, "two"], "null": null})");
  const std::string w = "paper.json";
  EXPECT_DOUBLE_EQ(get_or(j, "train.lr", 1.0, w), 0.0005);
  EXPECT_EQ(get_or(j, "train.epochs", 1, w), 500);
  EXPECT_DOUBLE_EQ(get_or(j, "train.epochs", 1.0, w), 500.0);  // integers are numbers
  EXPECT_EQ(get_or<std::string>(j, "train.name", "", w), "x");
  EXPECT_EQ(get_or(j, "train.dims", std::vector<int>{}, w), (std::vector<int>{64, 128}));
  EXPECT_TRUE(get_or(j, "train.flag", false, w));
  EXPECT_EQ(get_or(j, "train.missing", 7, w), 7);
  EXPECT_EQ(get_or(j, "absent.deeper", 7, w), 7);
  EXPECT_EQ(get_or(j, "null", 7, w), 7);
  EXPECT_EQ(get_or<int64_t>(j, "train.big", 0, w), 5000000000);
  EXPECT_EQ(get_required<int>(j, "train.epochs", w), 500);

  auto expect_msg = [&](const std::function<void()>& fn, std::vector<std::string> parts) {
    const std::string msg = error_of(fn);
    ASSERT_FALSE(msg.empty());
    for (const std::string& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << msg;
  };
  expect_msg([&] { get_or(j, "train.name", 1.0, w); },
             {"paper.json", "'train.name'", "a number", "string", "\"x\""});
  expect_msg([&] { get_or(j, "train.half", 1, w); }, {"'train.half'", "an integer", "2.5"});
  expect_msg([&] { get_or(j, "train.big", 1, w); }, {"'train.big'", "in range"});
  expect_msg([&] { get_or<unsigned>(j, "train.neg", 1u, w); }, {"'train.neg'", "non-negative"});
  expect_msg([&] { get_or(j, "train.epochs", false, w); }, {"'train.epochs'", "true or false"});
  expect_msg([&] { get_or(j, "list", std::vector<int>{}, w); }, {"'list[1]'", "an integer"});
  expect_msg([&] { get_or(j, "train.lr.x", 1.0, w); }, {"'train.lr'", "object"});
  expect_msg([&] { get_required<double>(j, "train.momentum", w); },
             {"paper.json", "'train.momentum'", "missing"});
  expect_msg(
      [&] {
        check_known_keys(j["train"], {"lr", "epochs"}, w);
      },
      {"paper.json", "unknown key", "lr, epochs"});
  check_known_keys(j, {"train", "list", "null"}, w);
}
