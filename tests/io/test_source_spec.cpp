#include <gtest/gtest.h>

#include "io/sources/source.hpp"
#include "io/sources/source_spec.hpp"

namespace gyrocal {
namespace {

TEST(SourceSpec, ParsesKindAddressAndOptions) {
  auto s = parse_source_spec("serial:/dev/ttyUSB0@115200,format=mongoose");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->kind, "serial");
  EXPECT_EQ(s->address, "/dev/ttyUSB0@115200");
  EXPECT_EQ(s->options.at("format"), "mongoose");
  auto h = parse_source_spec("hid:16c0:0486");
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->address, "16c0:0486");
  auto sim = parse_source_spec("sim,seed=3,noise=0.2");
  ASSERT_TRUE(sim.ok());
  EXPECT_EQ(sim->kind, "sim");
  EXPECT_TRUE(sim->address.empty());
  EXPECT_EQ(sim->to_string(), "sim,noise=0.2,seed=3");
}

TEST(SourceSpec, RejectsMalformedSpecs) {
  EXPECT_FALSE(parse_source_spec("").ok());
  EXPECT_FALSE(parse_source_spec(",seed=1").ok());
  EXPECT_FALSE(parse_source_spec("sim,seed").ok());
  EXPECT_FALSE(parse_source_spec("sim,seed=1,seed=2").ok());
  EXPECT_FALSE(parse_source_spec("replay:").ok());
}

TEST(SourceSpec, OpenSourceExplainsWhatIsWrong) {
  auto unknown = open_source("usb:1");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("unknown kind 'usb'"), std::string::npos);
  // The kinds this build has, from the one table that opens them.
  EXPECT_NE(unknown.error().message.find("this build has: " + source_usage()), std::string::npos);
  for (const SourceKind& k : source_kinds())
    EXPECT_NE(source_usage().find(k.usage), std::string::npos) << k.kind;
  auto option = open_source("sim,nosie=0.1");
  ASSERT_FALSE(option.ok());
  EXPECT_NE(option.error().message.find("unknown sim option 'nosie'"), std::string::npos);
  EXPECT_NE(option.error().message.find("noise"), std::string::npos);
  auto value = open_source("sim,noise=abc");
  ASSERT_FALSE(value.ok());
  EXPECT_NE(value.error().message.find("'abc' is not a number"), std::string::npos);
  auto seed = open_source("sim,seed=abc");
  ASSERT_FALSE(seed.ok());
  EXPECT_NE(seed.error().message.find("seed='abc' must be a whole number"), std::string::npos);
  auto replay = open_source("replay:/nonexistent-dir");
  ASSERT_FALSE(replay.ok());
  EXPECT_NE(replay.error().message.find("not a directory"), std::string::npos);
  EXPECT_TRUE(open_source("sim").ok());
}

}  // namespace
}  // namespace gyrocal
