// HID decoding: report descriptors parsed into fields, the sensor fields found and scaled,
// reports decoded; hex text and vendor layouts; and the parsers fuzzed.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <cmath>
#include <cstring>
#include <numbers>

#include "core/base/random.hpp"
#include "io/hid/hex_text.hpp"
#include "io/hid/hid_layout.hpp"
#include "io/hid/report_descriptor.hpp"
#include "io/hid/vendor_layout.hpp"
#include "tests/support/hid_descriptors.hpp"

namespace gyrocal::hid {
namespace {

using testing::DescriptorBuilder;

Layout layout_of(const std::vector<uint8_t>& bytes) {
  auto d = parse_report_descriptor(bytes);
  EXPECT_TRUE(d.ok()) << d.error().message;
  auto l = sensor_layout(*d);
  EXPECT_TRUE(l.ok()) << l.error().message;
  return *l;
}

void put16(std::vector<uint8_t>& r, size_t at, int v) {
  r[at] = static_cast<uint8_t>(v & 0xFF);
  r[at + 1] = static_cast<uint8_t>((v >> 8) & 0xFF);
}

TEST(ReportDescriptor, FieldsOfAGyrometerHaveTheirOffsetsSizesAndRanges) {
  auto d = parse_report_descriptor(testing::gyrometer_descriptor());
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_TRUE(d->numbered);
  EXPECT_EQ(d->data_bytes(ReportKind::kInput, 1), 8u);    // state, event, 3 × 16 bits
  EXPECT_EQ(d->data_bytes(ReportKind::kFeature, 1), 6u);  // 2 selectors + a 32-bit interval
  int axes = 0;
  for (const ReportField& f : d->fields) {
    if (f.kind != ReportKind::kInput || usage_id(f.usage) < 0x457) continue;
    EXPECT_EQ(f.bit_offset, 16u + 16u * static_cast<uint32_t>(axes));
    EXPECT_EQ(f.bit_size, 16u);
    EXPECT_EQ(f.logical_min, -32767);
    EXPECT_EQ(f.logical_max, 32767);
    EXPECT_EQ(f.unit_exponent, -2);
    ASSERT_EQ(f.collections.size(), 1u);
    EXPECT_EQ(f.collections[0].usage, usage(0x20, 0x76));
    ++axes;
  }
  EXPECT_EQ(axes, 3);
}

TEST(SensorLayout, GyrometerReportsDecodeToDegreesPerSecond) {
  const Layout l = layout_of(testing::gyrometer_descriptor());
  EXPECT_EQ(l.fields.size(), 3u);
  EXPECT_NEAR(l.lsb_dps(), 0.01, 1e-15);
  EXPECT_NEAR(l.full_scale_dps(), 327.67, 1e-9);
  EXPECT_EQ(l.switches.size(), 2u);
  ASSERT_EQ(l.report_intervals.size(), 1u);
  for (const auto& s : l.switches) EXPECT_EQ(s.on_value, 1);  // the second selector, from 0
  ReportDecoder decoder(l, Channels{});
  std::vector<uint8_t> report(9, 0);
  report[0] = 1;
  put16(report, 3, 20000);  // 200.00 °/s
  put16(report, 5, -1234);  // −12.34
  put16(report, 7, 1);      // 0.01
  auto s = decoder.decode(report, 0.5);
  ASSERT_TRUE(s.ok()) << s.error().message;
  ASSERT_TRUE(s->has_value());
  EXPECT_NEAR((*s)->gyro_dps.x(), 200.0, 1e-12);
  EXPECT_NEAR((*s)->gyro_dps.y(), -12.34, 1e-12);
  EXPECT_NEAR((*s)->gyro_dps.z(), 0.01, 1e-12);
  EXPECT_EQ((*s)->t_s, 0.5);
}

TEST(SensorLayout, NullValuesAndOtherReportsGiveNoSample) {
  ReportDecoder decoder(layout_of(testing::gyrometer_descriptor()), Channels{});
  std::vector<uint8_t> report(9, 0);
  report[0] = 1;
  put16(report, 5, -32768);  // 0x8000: outside the logical range, HID's "no reading"
  auto s = decoder.decode(report, 0);
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(s->has_value());
  std::vector<uint8_t> other = {7, 1, 2, 3};
  auto o = decoder.decode(other, 0);
  ASSERT_TRUE(o.ok());
  EXPECT_FALSE(o->has_value());
}

TEST(SensorLayout, AShortReportIsAnErrorNamingItsIdAndLengths) {
  ReportDecoder decoder(layout_of(testing::gyrometer_descriptor()), Channels{});
  std::vector<uint8_t> report = {1, 0, 0, 0x10};
  auto s = decoder.decode(report, 0);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("report id 1: 3 data bytes, the layout needs 8"),
            std::string::npos)
      << s.error().message;
}

TEST(SensorLayout, AHubCombinesItsSensorsAndConvertsTheirUnits) {
  const Layout l = layout_of(testing::hub_descriptor());
  const Channels c = l.channels();
  EXPECT_TRUE(c.accel);
  EXPECT_FALSE(c.mag);
  EXPECT_TRUE(c.temp);
  EXPECT_EQ(l.switches.size(), 6u);
  ReportDecoder decoder(l, c);
  std::vector<uint8_t> gyro(7, 0), accel(7, 0), temp(3, 0);
  gyro[0] = 1;
  put16(gyro, 1, 3491);  // 3.491 rad/s
  accel[0] = 2;
  put16(accel, 5, -981);  // −981 cm/s² on z
  temp[0] = 3;
  put16(temp, 1, 29815);  // 298.15 K
  auto first = decoder.decode(gyro, 0);
  ASSERT_TRUE(first.ok());
  EXPECT_FALSE(first->has_value()) << "a sample before the accelerometer and thermometer report";
  EXPECT_EQ(decoder.missing(), "accel, temp");
  ASSERT_TRUE(decoder.decode(accel, 0.001).ok());
  ASSERT_TRUE(decoder.decode(temp, 0.002).ok());
  auto s = decoder.decode(gyro, 0.003);
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(s->has_value());
  EXPECT_NEAR((*s)->gyro_dps.x(), 3.491 * 180 / std::numbers::pi, 1e-9);
  EXPECT_NEAR((*s)->accel_g.z(), -981 / 980.665, 1e-12);
  EXPECT_NEAR((*s)->temp_c, 25.0, 1e-9);
}

TEST(SensorLayout, AnUnusableLogicalRangeDoesNotRejectReadings) {
  const Layout l = layout_of(testing::laptop_hub_gyro_descriptor());
  ASSERT_EQ(l.fields.size(), 3u);
  EXPECT_FALSE(l.fields[0].valid.has_value());
  EXPECT_EQ(l.fields[0].encoding, Encoding::kSigned);
  ReportDecoder decoder(l, Channels{});
  std::vector<uint8_t> report(14, 0);
  report[0] = 2;
  const int32_t values[3] = {20000, -150, 0};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 4; ++b)
      report[2 + 4 * a + b] = static_cast<uint8_t>(static_cast<uint32_t>(values[a]) >> (8 * b));
  auto s = decoder.decode(report, 0);
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(s->has_value());
  EXPECT_NEAR((*s)->gyro_dps.x(), 200.0, 1e-12);
  EXPECT_NEAR((*s)->gyro_dps.y(), -1.5, 1e-12);
}

TEST(SensorLayout, UnnumberedReportsHaveNoIdByte) {
  DescriptorBuilder d;
  d.usage_page(0x20).usage(0x76).collection(1).gyro_axes(0).end_collection();
  const Layout l = layout_of(d.bytes());
  EXPECT_FALSE(l.numbered);
  ReportDecoder decoder(l, Channels{});
  std::vector<uint8_t> report(6, 0);
  put16(report, 0, -5);
  auto s = decoder.decode(report, 0);
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(s->has_value());
  EXPECT_EQ((*s)->gyro_dps.x(), -5.0);
}

TEST(SensorLayout, PhysicalRangeAndPushPopApply) {
  DescriptorBuilder d;
  d.usage_page(0x20).usage(0x76).collection(1);
  d.item(0xA4, 0, 0);  // Push
  d.logical(0, 4095).physical(-2000, 2000).report_size(12).report_count(1);
  d.usage(0x457).input().usage(0x458).input().usage(0x459).input();
  d.item(0xB4, 0, 0);                            // Pop: the sizes and ranges before the Push
  d.report_size(4).report_count(1).input(0x01);  // padding to a whole byte
  d.end_collection();
  const Layout l = layout_of(d.bytes());
  ASSERT_EQ(l.fields.size(), 3u);
  EXPECT_EQ(l.fields[1].bit_offset, 12u);
  EXPECT_EQ(l.data_bytes.at(0), 5u);
  ReportDecoder decoder(l, Channels{});
  // x = 4095 in bits 0–11, y = 0 in bits 12–23, z = 0x800 in bits 24–35, then padding.
  const std::vector<uint8_t> report = {0xFF, 0x0F, 0x00, 0x00, 0x08};
  auto s = decoder.decode(report, 0);
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(s->has_value());
  EXPECT_NEAR((*s)->gyro_dps.x(), 2000, 1e-9);
  EXPECT_NEAR((*s)->gyro_dps.y(), -2000, 1e-9);
  EXPECT_NEAR((*s)->gyro_dps.z(), -2000 + 4000.0 * 2048 / 4095, 1e-9);
}

TEST(SensorLayout, UnitExponentIsAFourBitNibbleOrAWholeSignedByte) {
  for (int written : {0x0E, 0xFE}) {
    DescriptorBuilder d;
    d.usage_page(0x20).usage(0x76).collection(1);
    for (int axis : {0x457, 0x458, 0x459})
      d.usage(axis)
          .logical(-32767, 32767)
          .report_size(16)
          .report_count(1)
          .item(0x54, written, 1)
          .input();
    d.end_collection();
    EXPECT_NEAR(layout_of(d.bytes()).fields[0].scale, 0.01, 1e-15) << written;
  }
}

TEST(SensorLayout, ErrorsNameWhatIsWrongAndWhere) {
  auto cut = parse_report_descriptor(std::vector<uint8_t>{0x05, 0x20, 0x26, 0xFF});
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.error().message.find("byte 2: item 0x26 needs 2 data byte(s), 1 left"),
            std::string::npos)
      << cut.error().message;
  auto unbalanced = parse_report_descriptor(std::vector<uint8_t>{0xC0});
  ASSERT_FALSE(unbalanced.ok());
  EXPECT_NE(unbalanced.error().message.find("End Collection without a Collection"),
            std::string::npos);
  DescriptorBuilder mouse;  // a generic-desktop device: no angular velocity
  mouse.usage_page(0x01)
      .usage(0x02)
      .collection(1)
      .usage(0x30)
      .logical(-127, 127)
      .report_size(8)
      .report_count(1)
      .input()
      .end_collection();
  auto d = parse_report_descriptor(mouse.bytes());
  ASSERT_TRUE(d.ok());
  auto l = sensor_layout(*d);
  ASSERT_FALSE(l.ok());
  EXPECT_NE(l.error().message.find("vendor layout file"), std::string::npos) << l.error().message;
  DescriptorBuilder odd;
  odd.usage_page(0x20).usage(0x76).collection(1).unit(0x1001);
  odd.gyro_axes(0).end_collection();
  auto od = parse_report_descriptor(odd.bytes());
  ASSERT_TRUE(od.ok());
  auto ol = sensor_layout(*od);
  ASSERT_FALSE(ol.ok());
  EXPECT_NE(ol.error().message.find("unit 0x1001"), std::string::npos) << ol.error().message;
}

TEST(HexText, ReadsSpacedPrefixedPackedAndCommentedBytes) {
  auto a = parse_hex_bytes("05 20 09 76", "t");
  auto b = parse_hex_bytes("0x05, 0x20,\t/* usage page */ 0x09, 0x76, // gyro\n", "t");
  auto c = parse_hex_bytes("05200976", "t");
  auto d = parse_hex_bytes("# a sensor\n05 20\n09 76\n", "t");
  const std::vector<uint8_t> want = {0x05, 0x20, 0x09, 0x76};
  for (const auto* r : {&a, &b, &c, &d}) {
    ASSERT_TRUE(r->ok()) << r->error().message;
    EXPECT_EQ(**r, want);
  }
  auto bad = parse_hex_bytes("05 20\n09 7g\n", "desc.txt");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message,
            "desc.txt line 2 column 4: '7g' is not a hex byte (write bytes as 05 20, 0x05, 0x20 or "
            "0520)");
  auto binary = descriptor_bytes(std::string("\x05\x20\x09\x76", 4), "d.bin");
  ASSERT_TRUE(binary.ok());
  EXPECT_EQ(*binary, want);
}

TEST(VendorLayout, DecodesBigEndianIntegersAndFloats) {
  auto l = parse_vendor_layout(R"(report_id = 3
[[field]]
channel = "gx"
offset = 0
type = "i16"
endian = "big"
scale = 0.1
[[field]]
channel = "gy"
offset = 2
type = "f32"
[[field]]
channel = "gz"
offset = 6
type = "u8"
scale = 2
add = -10
)",
                               "teensy.toml");
  ASSERT_TRUE(l.ok()) << l.error().message;
  EXPECT_TRUE(l->numbered);
  ReportDecoder decoder(*l, Channels{});
  std::vector<uint8_t> report = {3, 0xFF, 0x38, 0, 0, 0, 0, 7};  // gx = −200 → −20
  const float gy = 12.5f;
  std::memcpy(&report[3], &gy, 4);
  auto s = decoder.decode(report, 0);
  ASSERT_TRUE(s.ok()) << s.error().message;
  ASSERT_TRUE(s->has_value());
  EXPECT_NEAR((*s)->gyro_dps.x(), -20.0, 1e-12);
  EXPECT_EQ((*s)->gyro_dps.y(), 12.5);
  EXPECT_EQ((*s)->gyro_dps.z(), 4.0);
}

TEST(VendorLayout, ErrorsNameTheFileAndLine) {
  auto bad_type =
      parse_vendor_layout("[[field]]\nchannel = \"gx\"\noffset = 0\ntype = \"int16\"\n", "v.toml");
  ASSERT_FALSE(bad_type.ok());
  EXPECT_NE(bad_type.error().message.find("v.toml:1: type 'int16' is not one of"),
            std::string::npos)
      << bad_type.error().message;
  auto missing =
      parse_vendor_layout("[[field]]\nchannel = \"gx\"\noffset = 0\ntype = \"i16\"\n", "v.toml");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("no field for gy"), std::string::npos);
  auto unknown = parse_vendor_layout("report = 1\n", "v.toml");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("v.toml:1: unknown key 'report'"), std::string::npos);
  for (const char* id : {"1e300", "2.0", "-1", "256", "\"3\""}) {
    auto r = parse_vendor_layout(std::string("report_id = ") + id + "\n", "v.toml");
    ASSERT_FALSE(r.ok()) << id;
    EXPECT_NE(r.error().message.find("v.toml:1: report_id must be an integer from 0"),
              std::string::npos)
        << r.error().message;
  }
  // TOML spells nan and inf; neither is an offset, a scale or an addend.
  for (const char* field : {"offset = nan", "offset = inf", "offset = 1e300", "offset = 2.5",
                            "offset = 0\nscale = inf", "offset = 0\nadd = nan"}) {
    auto r = parse_vendor_layout(
        std::string("[[field]]\nchannel = \"gx\"\ntype = \"i16\"\n") + field + "\n", "v.toml");
    ASSERT_FALSE(r.ok()) << field;
    EXPECT_NE(r.error().message.find("v.toml:"), std::string::npos) << r.error().message;
    EXPECT_TRUE(r.error().message.find("finite") != std::string::npos ||
                r.error().message.find("whole number of bytes") != std::string::npos)
        << r.error().message;
  }
}

TEST(VendorLayout, ARawHidBoardIsRefusedAsASensorAndReadWithItsLayout) {
  auto d = parse_report_descriptor(testing::raw_hid_descriptor());
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_FALSE(d->numbered);
  EXPECT_EQ(d->data_bytes(ReportKind::kInput, 0), 64u);
  EXPECT_EQ(d->data_bytes(ReportKind::kOutput, 0), 64u);
  auto as_sensor = sensor_layout(*d);
  ASSERT_FALSE(as_sensor.ok());
  EXPECT_NE(as_sensor.error().message.find("layout=FILE.toml"), std::string::npos);
  // The firmware sends int16 little-endian gyro counts of 1/16.4 °/s at bytes 0..5, then
  // accelerometer counts of 1/2048 g, then a float temperature.
  std::string toml;
  const char* names[] = {"gx", "gy", "gz", "ax", "ay", "az"};
  for (int i = 0; i < 6; ++i)
    toml += fmt::format("[[field]]\nchannel = \"{}\"\noffset = {}\ntype = \"i16\"\nscale = {}\n",
                        names[i], 2 * i, i < 3 ? "0.06097560975609756" : "0.00048828125");
  toml += "[[field]]\nchannel = \"temp\"\noffset = 12\ntype = \"f32\"\n";
  auto l = parse_vendor_layout(toml, "board.toml");
  ASSERT_TRUE(l.ok()) << l.error().message;
  const Channels c = l->channels();
  EXPECT_TRUE(c.accel && c.temp && !c.mag);
  ReportDecoder decoder(*l, c);
  std::vector<uint8_t> report(64, 0);
  put16(report, 0, 3280);   // 200 °/s
  put16(report, 10, 2048);  // 1 g on z
  const float t = 31.5f;
  std::memcpy(&report[12], &t, 4);
  auto s = decoder.decode(report, 0);
  ASSERT_TRUE(s.ok() && s->has_value());
  EXPECT_NEAR((*s)->gyro_dps.x(), 200.0, 1e-12);
  EXPECT_NEAR((*s)->accel_g.z(), 1.0, 1e-12);
  EXPECT_EQ((*s)->temp_c, 31.5);
}

// Whatever bytes arrive, the parsers answer with a value or an error: never a crash, a hang or
// a read outside the input (the sanitizer build runs these too).
TEST(HidFuzz, RandomAndMutatedDescriptorsAndReportsAreHandled) {
  Random rng(20261214);
  const std::vector<std::vector<uint8_t>> seeds = {testing::gyrometer_descriptor(),
                                                   testing::hub_descriptor(),
                                                   testing::laptop_hub_gyro_descriptor()};
  int parsed = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<uint8_t> bytes;
    if (trial % 3 == 0) {
      bytes.resize(static_cast<size_t>(rng.uniform() * 200));
      for (auto& b : bytes) b = static_cast<uint8_t>(rng.uniform() * 256);
    } else {
      bytes = seeds[static_cast<size_t>(trial) % seeds.size()];
      const int flips = 1 + static_cast<int>(rng.uniform() * 4);
      for (int k = 0; k < flips; ++k)
        bytes[static_cast<size_t>(rng.uniform() * static_cast<double>(bytes.size()))] =
            static_cast<uint8_t>(rng.uniform() * 256);
      if (rng.uniform() < 0.3)
        bytes.resize(static_cast<size_t>(rng.uniform() * static_cast<double>(bytes.size())));
    }
    auto d = parse_report_descriptor(bytes);
    if (!d) {
      EXPECT_FALSE(d.error().message.empty());
      continue;
    }
    auto l = sensor_layout(*d);
    if (!l) continue;
    ++parsed;
    ReportDecoder decoder(*l, l->channels());
    for (int r = 0; r < 20; ++r) {
      std::vector<uint8_t> report(static_cast<size_t>(rng.uniform() * 40));
      for (auto& b : report) b = static_cast<uint8_t>(rng.uniform() * 256);
      if (!report.empty() && rng.uniform() < 0.7)
        report[0] = static_cast<uint8_t>(1 + rng.uniform() * 3);
      auto s = decoder.decode(report, r);
      if (s && *s) {
        EXPECT_TRUE((*s)->gyro_dps.allFinite());
      }
    }
  }
  EXPECT_GT(parsed, 100) << "the mutations should leave many descriptors usable";
  for (int trial = 0; trial < 2000; ++trial) {
    std::string text;
    const int n = static_cast<int>(rng.uniform() * 60);
    for (int i = 0; i < n; ++i)
      text += "0123456789abcdefxX,; /*#\n\t{}g"[static_cast<size_t>(rng.uniform() * 30)];
    auto bytes = parse_hex_bytes(text, "fuzz");
    if (!bytes) {
      EXPECT_FALSE(bytes.error().message.empty());
    }
  }
}

}  // namespace
}  // namespace gyrocal::hid
