// `gyrocal noise` end to end: a simulated still record written as CSV, analysed by the binary.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "core/base/random.hpp"
#include "tests/support/cli_support.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/ulog_writer.hpp"

namespace gyrocal {
namespace {

using nlohmann::json;

using testing::gyrocal;

// Two hours at 50 Hz: white noise 0.01 °/s/√Hz and a bias random walk 1e-4 °/s/√s.
void write_still_record(const std::string& path, bool with_time) {
  std::ofstream out(path);
  out << (with_time ? "t,gx,gy,gz\n" : "gx,gy,gz\n");
  Random rng(5);
  const double fs = 50;
  double bias[3] = {0.2, -0.1, 0.05};
  for (int i = 0; i < 2 * 3600 * 50; ++i) {
    if (with_time) out << i / fs << ',';
    for (int a = 0; a < 3; ++a) {
      bias[a] += 1e-4 / std::sqrt(fs) * rng.normal();
      out << bias[a] + 0.01 * std::sqrt(fs) * rng.normal() << (a < 2 ? ',' : '\n');
    }
  }
}

// The same still record with t rounded down to 0.1 s (five rows a stamp): the rate and the
// Allan deviation are those of the exact stamps, and a note names the clock's tick.
TEST(NoiseCli, CoarseTimeStampsGiveTheSameAllanDeviation) {
  testing::TempDir dir;
  std::ofstream exact(dir / "exact.csv"), coarse(dir / "coarse.csv");
  exact << "t,gx,gy,gz\n";
  coarse << "t,gx,gy,gz\n";
  Random rng(9);
  for (int i = 0; i < 20 * 60 * 50; ++i) {
    const double t = i / 50.0;
    char values[96];
    std::snprintf(values, sizeof values, "%.6f,%.6f,%.6f\n", 0.07 * rng.normal(),
                  0.07 * rng.normal(), 0.07 * rng.normal());
    exact << t << ',' << values;
    coarse << std::floor(t * 10 + 1e-9) / 10 << ',' << values;
  }
  exact.close();
  coarse.close();
  const auto a = gyrocal("noise " + dir / "exact.csv" + " --no-terms --json");
  const auto b = gyrocal("noise " + dir / "coarse.csv" + " --no-terms --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const json ja = json::parse(a.out), jb = json::parse(b.out);
  EXPECT_NE(jb["warnings"].dump().find("the logger's clock ticks every 0.1 s (5 rows a tick)"),
            std::string::npos)
      << jb["warnings"];
  EXPECT_NEAR(jb["rate_hz"].get<double>(), 50, 1e-9);
  EXPECT_EQ(jb["gaps"], 0);
  for (const char* axis : {"x", "y", "z"}) {
    ASSERT_EQ(ja["axes"][axis]["adev_dps"].size(), jb["axes"][axis]["adev_dps"].size());
    for (size_t k = 0; k < ja["axes"][axis]["adev_dps"].size(); ++k)
      EXPECT_NEAR(jb["axes"][axis]["adev_dps"][k].get<double>(),
                  ja["axes"][axis]["adev_dps"][k].get<double>(),
                  1e-9 * ja["axes"][axis]["adev_dps"][k].get<double>());
  }
}

TEST(NoiseCli, JsonContractAndRecoveredTerms) {
  testing::TempDir dir;
  write_still_record(dir / "still.csv", true);
  const auto r = gyrocal("noise " + dir / "still.csv" + " --json --kalibr " + dir / "imu.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_NEAR(j["rate_hz"].get<double>(), 50, 1e-6);
  for (const char* axis : {"x", "y", "z"}) {
    const json& a = j["axes"][axis];
    ASSERT_EQ(a["tau_s"].size(), a["adev_dps"].size());
    ASSERT_EQ(a["tau_s"].size(), a["ci_low_dps"].size());
    ASSERT_EQ(a["tau_s"].size(), a["ci_high_dps"].size());
    ASSERT_EQ(a["tau_s"].size(), a["n"].size());
    EXPECT_EQ(a["tau_s"][0].get<double>(), 0.02);
    const json& t = j["terms"][axis];
    EXPECT_NEAR(t["noise_density_dps_per_sqrt_hz"].get<double>(), 0.01, 0.0005) << axis;
    EXPECT_NEAR(t["arw_deg_per_sqrt_h"].get<double>(), 0.6, 0.03) << axis;
    for (const char* key :
         {"noise_density_dps_per_sqrt_hz", "arw_deg_per_sqrt_h", "bias_instability_deg_per_h",
          "rate_random_walk_deg_per_h_per_sqrt_h"}) {
      ASSERT_TRUE(t.contains(key)) << key;
      ASSERT_TRUE(t.contains(std::string(key) + "_std")) << key;
      ASSERT_TRUE(t.contains(std::string(key) + "_upper")) << key;
    }
    // White noise and a random walk, nothing else: those two are fitted, the rest bounded.
    EXPECT_EQ(t["fitted"], json::array({"white", "rate_random_walk"})) << axis;
    EXPECT_TRUE(t["quantization_deg"].is_null());
    EXPECT_GT(t["quantization_deg_upper"].get<double>(), 0);
    EXPECT_TRUE(t["noise_density_dps_per_sqrt_hz_upper"].is_null());
    EXPECT_GT(t["rate_random_walk_deg_per_h_per_sqrt_h_std"].get<double>(), 0);
  }
  // Every axis walks at 1e-4 °/s/√s: the calibration plan's bias walk.
  EXPECT_NEAR(j["plan_bias_rw_dps_per_sqrt_s"].get<double>(), 1e-4, 0.25e-4);
  EXPECT_FALSE(j["warnings"].empty());  // two hours: shorter than the 3 h a noise model wants
  const std::string yaml = testing::read_text(dir / "imu.yaml");
  EXPECT_NE(yaml.find("gyroscope_noise_density: 1.7"), std::string::npos)
      << yaml;  // 0.01 °/s/√Hz in rad
  EXPECT_NE(yaml.find("update_rate: 50"), std::string::npos);
  EXPECT_NE(yaml.find("gyroscope_random_walk:"), std::string::npos);
}

// Twenty minutes still with an accelerometer: its white noise 2e-4 g/√Hz (0.2 mg/√Hz, an
// MPU-class part) is recovered in its own units, and Kalibr's file gets both sensors' figures
// whichever sensor the report is of. A log without the accelerometer's columns is refused
// for --sensor accel, and its imu.yaml says what Kalibr still needs.
TEST(NoiseCli, TheAccelerometerColumnsGiveItsNoiseAndKalibrBothSensors) {
  testing::TempDir dir;
  {
    std::ofstream out(dir / "still.csv");
    out << "t,gx,gy,gz,ax,ay,az\n";
    Random rng(11);
    const double fs = 50;
    for (int i = 0; i < 20 * 60 * 50; ++i) {
      out << i / fs;
      for (int a = 0; a < 3; ++a) out << ',' << 0.01 * std::sqrt(fs) * rng.normal();
      for (int a = 0; a < 3; ++a)
        out << ',' << (a == 2 ? 1.0 : 0.0) + 2e-4 * std::sqrt(fs) * rng.normal();
      out << '\n';
    }
  }
  const auto r =
      gyrocal("noise " + dir / "still.csv" + " --sensor accel --json --kalibr " + dir / "imu.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["sensor"], "accel");
  EXPECT_TRUE(j["plan_bias_rw_dps_per_sqrt_s"].is_null());
  for (const char* axis : {"x", "y", "z"}) {
    ASSERT_EQ(j["axes"][axis]["tau_s"].size(), j["axes"][axis]["adev_g"].size());
    const json& t = j["terms"][axis];
    const double n_ug = t["noise_density_ug_per_sqrt_hz"].get<double>();
    EXPECT_NEAR(n_ug, 200, 4 * t["noise_density_ug_per_sqrt_hz_std"].get<double>() + 2) << axis;
    // VRW: 2e-4 g/√Hz · 9.80665 m/s²/g · 60 √s/√h.
    EXPECT_NEAR(t["vrw_m_per_s_per_sqrt_h"].get<double>(), 2e-4 * 9.80665 * 60, 0.05 * 0.118);
  }
  const std::string yaml = testing::read_text(dir / "imu.yaml");
  EXPECT_NE(yaml.find("gyroscope_noise_density: 1.7"), std::string::npos) << yaml;
  // 2e-4 g/√Hz in m/s²/√Hz.
  EXPECT_NE(yaml.find("accelerometer_noise_density: 1.9"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("accelerometer_random_walk: "), std::string::npos) << yaml;
  const auto text = gyrocal("noise " + dir / "still.csv" + " --sensor accel");
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("accelerometer's overlapping Allan deviation, g"), std::string::npos);
  EXPECT_NE(text.out.find("ug/sqrt(Hz)"), std::string::npos) << text.out;

  write_still_record(dir / "gyro.csv", true);
  const auto refused = gyrocal("noise " + dir / "gyro.csv" + " --sensor accel");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("no accelerometer columns (ax, ay, az"), std::string::npos)
      << refused.err;
  ASSERT_EQ(gyrocal("noise " + dir / "gyro.csv" + " --kalibr " + dir / "gyro.yaml").exit_code, 0);
  EXPECT_NE(testing::read_text(dir / "gyro.yaml").find("the record has no accelerometer columns"),
            std::string::npos);
}

TEST(NoiseCli, RateInsteadOfTimeAndTauLists) {
  testing::TempDir dir;
  write_still_record(dir / "still.csv", false);
  EXPECT_EQ(gyrocal("noise " + dir / "still.csv").exit_code, 2);
  const auto r = gyrocal("noise " + dir / "still.csv" + " --rate 50 --taus 0.1,1,10 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["axes"]["x"]["tau_s"], json::array({0.1, 1.0, 10.0}));
  EXPECT_EQ(gyrocal("noise " + dir / "still.csv" + " --rate 50 --taus 0.1,abc").exit_code, 2);
  const auto text = gyrocal("noise " + dir / "still.csv" + " --rate 50 --taus decade");
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("noise density"), std::string::npos);
}

// The same record as a logger in another locale writes it: semicolons, decimal commas,
// milliseconds and mdps under its own names. The column map reads the same Allan deviation.
TEST(NoiseCli, AColumnMapReadsTheSameRecordInAnotherShape) {
  testing::TempDir dir;
  write_still_record(dir / "still.csv", true);
  std::ifstream in(dir / "still.csv");
  std::ofstream out(dir / "eu.csv");
  std::string line;
  std::getline(in, line);
  out << "zeit_ms;drehrate_x;drehrate_y;drehrate_z\n";
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::istringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) v.push_back(std::stod(f));
    std::string row = fmt::format("{:.6f};{:.9g};{:.9g};{:.9g}\n", v[0] * 1000, v[1] * 1000,
                                  v[2] * 1000, v[3] * 1000);
    std::replace(row.begin(), row.end(), '.', ',');
    out << row;
  }
  out.close();
  const auto a = gyrocal("noise " + dir / "still.csv" + " --no-terms --json");
  const auto b = gyrocal("noise " + dir / "eu.csv" +
                         " --columns t=zeit_ms:ms,gx=drehrate_x:mdps,gy=drehrate_y:mdps,"
                         "gz=drehrate_z:mdps --separator semicolon --no-terms --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const json ja = json::parse(a.out), jb = json::parse(b.out);
  const auto& x = ja["axes"]["x"]["adev_dps"];
  const auto& y = jb["axes"]["x"]["adev_dps"];
  ASSERT_GT(x.size(), 10u);
  ASSERT_EQ(x.size(), y.size());
  for (size_t i = 0; i < x.size(); ++i)
    EXPECT_NEAR(y[i].get<double>(), x[i].get<double>(), 1e-6 * x[i].get<double>());
  EXPECT_EQ(gyrocal("noise " + dir / "eu.csv" + " --columns gx=drehrate_x:rpm").exit_code, 2);
}

// --no-terms: the same Allan curve, no terms (and so no Kalibr file, which is made of them).
TEST(NoiseCli, TheAllanDeviationAloneIsTheSameCurveWithoutTerms) {
  testing::TempDir dir;
  write_still_record(dir / "still.csv", true);
  const auto whole = gyrocal("noise " + dir / "still.csv" + " --json");
  const auto curve = gyrocal("noise " + dir / "still.csv" + " --json --no-terms");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  ASSERT_EQ(curve.exit_code, 0) << curve.err;
  const json w = json::parse(whole.out), c = json::parse(curve.out);
  for (const char* axis : {"x", "y", "z"}) {
    EXPECT_EQ(c["axes"][axis]["adev_dps"], w["axes"][axis]["adev_dps"]) << axis;
    EXPECT_TRUE(c["terms"][axis].is_null()) << axis;
    EXPECT_FALSE(w["terms"][axis].is_null()) << axis;
  }
  EXPECT_TRUE(c["plan_bias_rw_dps_per_sqrt_s"].is_null());
  const auto text = gyrocal("noise " + dir / "still.csv");
  EXPECT_NE(text.out.find("for the calibration plan: [fit] bias_rw_dps_per_sqrt_s = "),
            std::string::npos)
      << text.out;
  const auto refused =
      gyrocal("noise " + dir / "still.csv" + " --no-terms --kalibr " + dir / "k.yaml");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("--kalibr excludes --no-terms"), std::string::npos) << refused.err;
}

TEST(NoiseCli, AOneHertzLogInSecondsIsValidAndMillisecondsAreNamed) {
  testing::TempDir dir;
  std::string seconds = "t,gx,gy,gz\n", millis = seconds;
  Random rng(2);
  for (int i = 0; i < 4000; ++i) {
    const std::string rates = std::to_string(0.01 * rng.normal()) + "," +
                              std::to_string(0.01 * rng.normal()) + "," +
                              std::to_string(0.01 * rng.normal()) + "\n";
    seconds += std::to_string(i) + "," + rates;
    millis += std::to_string(20 * i) + "," + rates;  // 50 Hz, t in ms
  }
  testing::write_text(dir / "slow.csv", seconds);
  testing::write_text(dir / "ms.csv", millis);
  const auto slow = gyrocal("noise " + dir / "slow.csv" + " --json");
  ASSERT_EQ(slow.exit_code, 0) << slow.err;
  const json j = json::parse(slow.out);
  EXPECT_NEAR(j["rate_hz"].get<double>(), 1.0, 1e-9);
  EXPECT_NE(j["warnings"].dump().find("if it is in milliseconds"), std::string::npos);
  EXPECT_EQ(gyrocal("noise " + dir / "slow.csv" + " --rate 1").exit_code, 0);
  const auto conflict = gyrocal("noise " + dir / "slow.csv" + " --rate 100");
  EXPECT_EQ(conflict.exit_code, 2);
  EXPECT_NE(conflict.err.find("but --rate says 100 Hz"), std::string::npos) << conflict.err;
  const auto ms = gyrocal("noise " + dir / "ms.csv");
  EXPECT_EQ(ms.exit_code, 2);
  EXPECT_NE(ms.err.find("if it is in milliseconds, divide it by 1000"), std::string::npos)
      << ms.err;
  const auto ms_rate = gyrocal("noise " + dir / "ms.csv" + " --rate 50");
  EXPECT_EQ(ms_rate.exit_code, 2);
  EXPECT_NE(ms_rate.err.find("t is in milliseconds"), std::string::npos) << ms_rate.err;
}

TEST(NoiseCli, BadInputNamesTheFile) {
  testing::TempDir dir;
  testing::write_text(dir / "bad.csv", "t,gx,gy,gz\n0,1,2,3\n0.02,1,x,3\n");
  const auto r = gyrocal("noise " + dir / "bad.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.csv:3: column 'gy'"), std::string::npos) << r.err;
  EXPECT_EQ(gyrocal("noise " + dir / "missing.csv").exit_code, 2);
}

// A still log that is not still: 1 kHz, the IMU lifted after 1.35 s (turned at 40 °/s for a
// second, then put down). `noise` refuses it, naming the span and the still part to analyse;
// --from/--to analyse that part; --allow-motion goes on with a warning. A bias drifting with the
// temperature (1 °/s over the record) is no motion.
TEST(NoiseCli, ALogInWhichTheIMUMovedIsRefusedNamingTheSpans) {
  testing::TempDir dir;
  auto write = [&](const std::string& name, bool lifted) {
    std::ofstream out(dir / name);
    out << "t,gx,gy,gz\n";
    Random rng(3);
    const double fs = 1000;
    for (int i = 0; i < 60 * 1000; ++i) {
      const double t = i / fs;
      const double lift = lifted && t >= 1.35 && t < 2.35 ? 40 : 0;
      const double drift = t / 60;  // °/s: a warm-up
      out << t << ',' << 0.3 + drift + lift + 0.05 * rng.normal() << ','
          << -0.2 + 0.05 * rng.normal() << ',' << 0.1 + 0.5 * lift + 0.05 * rng.normal() << '\n';
    }
  };
  write("lifted.csv", true);
  write("warming.csv", false);
  const auto refused = gyrocal("noise " + dir / "lifted.csv" + " --no-terms");
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("the IMU moved: 1.30–2.40 s (up to 3"), std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("--from 2.40 --to 60.00"), std::string::npos) << refused.err;
  const auto json_refused = gyrocal("noise " + dir / "lifted.csv" + " --no-terms --json");
  EXPECT_EQ(json_refused.exit_code, 2);
  EXPECT_EQ(json::parse(json_refused.out)["error"]["code"], "bad_input");
  const auto part =
      gyrocal("noise " + dir / "lifted.csv" + " --from 2.5 --to 60 --no-terms --json");
  ASSERT_EQ(part.exit_code, 0) << part.err;
  const json p = json::parse(part.out);
  EXPECT_NEAR(p["from_s"].get<double>(), 2.5, 1e-9);
  EXPECT_NEAR(p["duration_s"].get<double>(), 57.5, 1e-6);
  EXPECT_TRUE(p["motion"].empty());
  const auto allowed = gyrocal("noise " + dir / "lifted.csv" + " --allow-motion --no-terms --json");
  ASSERT_EQ(allowed.exit_code, 0) << allowed.err;
  const json a = json::parse(allowed.out);
  ASSERT_EQ(a["motion"].size(), 1u);
  EXPECT_NE(a["warnings"].dump().find("--allow-motion"), std::string::npos);
  const auto warming = gyrocal("noise " + dir / "warming.csv" + " --no-terms --json");
  EXPECT_EQ(warming.exit_code, 0) << warming.err;
  EXPECT_EQ(gyrocal("noise " + dir / "warming.csv" + " --from 30 --to 20").exit_code, 2);
}

// The other sensor sees what the analysed one cannot: the bench knocked (the cube pushed 100 mg
// one way for 0.3 s and back, no turn) leaves the gyro's rate alone; a turn about the vertical
// (40 °/s for a second) leaves gravity where it was. `noise` refuses each log naming the sensor
// that saw it, and the JSON says whose span it is.
TEST(NoiseCli, TheOtherSensorsMotionRefusesTheLogToo) {
  testing::TempDir dir;
  auto write = [&](const std::string& name, bool knock, bool turn) {
    std::ofstream out(dir / name);
    out << "t,gx,gy,gz,ax,ay,az\n";
    Random rng(5);
    const double fs = 200;
    for (int i = 0; i < 120 * 200; ++i) {
      const double t = i / fs;
      const double push = !knock ? 0 : t >= 40 && t < 40.3 ? 0.1 : t >= 40.3 && t < 40.6 ? -0.1 : 0;
      const double yaw = turn && t >= 60 && t < 61 ? 40 : 0;
      out << t << ',' << 0.3 + 0.05 * rng.normal() << ',' << -0.2 + 0.05 * rng.normal() << ','
          << 0.1 + yaw + 0.05 * rng.normal() << ',' << push + 0.002 * rng.normal() << ','
          << 0.002 * rng.normal() << ',' << 1 + 0.002 * rng.normal() << '\n';
    }
  };
  write("knocked.csv", true, false);
  write("turned.csv", false, true);
  const auto knocked = gyrocal("noise " + dir / "knocked.csv" + " --no-terms");
  EXPECT_EQ(knocked.exit_code, 2) << knocked.err;
  EXPECT_NE(knocked.err.find("the IMU moved: the accelerometer saw 40.0"), std::string::npos)
      << knocked.err;
  EXPECT_NE(knocked.err.find("mg of noise"), std::string::npos) << knocked.err;
  EXPECT_NE(knocked.err.find("--from 40.60 --to 120.00"), std::string::npos) << knocked.err;
  const auto turned = gyrocal("noise " + dir / "turned.csv" + " --sensor accel --no-terms");
  EXPECT_EQ(turned.exit_code, 2) << turned.err;
  EXPECT_NE(turned.err.find("the IMU moved: the gyro saw 60.00–61.00 s (up to 40 °/s)"),
            std::string::npos)
      << turned.err;
  const auto allowed =
      gyrocal("noise " + dir / "knocked.csv" + " --no-terms --allow-motion --json");
  ASSERT_EQ(allowed.exit_code, 0) << allowed.err;
  const json a = json::parse(allowed.out);
  ASSERT_EQ(a["motion"].size(), 1u);
  EXPECT_EQ(a["motion"][0]["sensor"], "accel");
  EXPECT_NEAR(a["motion"][0]["peak"].get<double>(), 0.1, 0.01);  // g
  EXPECT_EQ(gyrocal("noise " + dir / "knocked.csv" + " --to 39.5 --no-terms").exit_code, 0);
  EXPECT_EQ(gyrocal("noise " + dir / "turned.csv" + " --no-terms").exit_code, 2);
}

// A PX4 log read where a CSV goes: ten minutes still at 200 Hz in sensor_combined (rad/s and
// m/s², as PX4 logs them) give the Allan deviation of the same samples written as a CSV in °/s,
// and their noise density within its standard error; sensor_gyro beside it makes the gyro's
// topic a choice the error names, and --list shows both.
TEST(NoiseCli, APx4LogsTopicIsReadAsTheSameRecordAsACsv) {
  testing::TempDir dir;
  using testing::ULogWriter;
  ULogWriter w;
  w.format(
      "sensor_combined:uint64_t timestamp;float[3] gyro_rad;uint32_t gyro_integral_dt;"
      "int32_t accelerometer_timestamp_relative;float[3] accelerometer_m_s2;"
      "uint32_t accelerometer_integral_dt;uint8_t accelerometer_clipping;uint8_t[3] _padding0;");
  w.format(
      "sensor_gyro:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;"
      "float y;float z;float temperature;uint32_t error_count;");
  w.add(0, 0, "sensor_combined").add(0, 1, "sensor_gyro");
  std::ofstream csv(dir / "same.csv");
  csv << "t,gx,gy,gz,ax,ay,az\n";
  Random rng(21);
  const double fs = 200, density_dps = 0.005, density_g = 2e-4;
  constexpr double kDegPerRad = 57.29577951308232, kG = 9.80665;
  for (int i = 0; i < 10 * 60 * 200; ++i) {
    const uint64_t t_us = 5000000 + 5000 * static_cast<uint64_t>(i);
    float g[3], a[3];
    for (int k = 0; k < 3; ++k) {
      g[k] = static_cast<float>((0.1 + density_dps * std::sqrt(fs) * rng.normal()) / kDegPerRad);
      a[k] =
          static_cast<float>(((k == 2 ? -1 : 0) + density_g * std::sqrt(fs) * rng.normal()) * kG);
    }
    std::string payload = ULogWriter::le(t_us, 8);
    for (float v : g) payload += ULogWriter::f32(v);
    payload += ULogWriter::le(5000, 4) + ULogWriter::le(0, 4);
    for (float v : a) payload += ULogWriter::f32(v);
    payload += ULogWriter::le(5000, 4) + ULogWriter::le(0, 1);
    w.data(0, payload);
    if (i % 200 == 0)
      w.data(1, ULogWriter::le(t_us, 8) + ULogWriter::le(t_us, 8) + ULogWriter::le(1, 4) +
                    std::string(20, '\0'));
    csv << fmt::format("{:.6f},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", t_us * 1e-6,
                       g[0] * kDegPerRad, g[1] * kDegPerRad, g[2] * kDegPerRad, a[0] / kG,
                       a[1] / kG, a[2] / kG);
  }
  csv.close();
  testing::write_text(dir / "still.ulg", w.bytes());

  const auto several = gyrocal("noise " + dir / "still.ulg");
  EXPECT_EQ(several.exit_code, 2);
  EXPECT_NE(several.err.find("several topics carry the gyro's readings: sensor_combined "
                             "(120000 messages), sensor_gyro (600 messages); choose one with "
                             "--topic"),
            std::string::npos)
      << several.err;
  const auto missing = gyrocal("noise " + dir / "still.ulg" + " --topic sensor_mag --json");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(json::parse(missing.out)["error"]["message"].get<std::string>().find(
                "no topic sensor_mag; its IMU topics: sensor_combined, sensor_gyro"),
            std::string::npos);

  const auto list = gyrocal("noise " + dir / "still.ulg" + " --list --json");
  ASSERT_EQ(list.exit_code, 0) << list.err;
  const json topics = json::parse(list.out)["topics"];
  ASSERT_EQ(topics.size(), 2u);
  EXPECT_EQ(topics[0]["topic"], "sensor_combined");
  EXPECT_EQ(topics[0]["count"], 120000);
  EXPECT_NEAR(topics[0]["rate_hz"].get<double>(), 200, 1e-6);
  EXPECT_EQ(topics[0]["reads"], json::array({"gyro", "accel"}));
  const auto text = gyrocal("noise " + dir / "still.ulg" + " --list");
  EXPECT_NE(text.out.find("ULog v1, 2 topics"), std::string::npos) << text.out;

  for (const char* sensor : {"gyro", "accel"}) {
    const std::string args = std::string(" --sensor ") + sensor + " --json";
    const auto from_log = gyrocal("noise " + dir / "still.ulg" + " --topic sensor_combined" + args);
    const auto from_csv = gyrocal("noise " + dir / "same.csv" + args);
    ASSERT_EQ(from_log.exit_code, 0) << from_log.err;
    ASSERT_EQ(from_csv.exit_code, 0) << from_csv.err;
    const json l = json::parse(from_log.out), c = json::parse(from_csv.out);
    EXPECT_NEAR(l["rate_hz"].get<double>(), 200, 1e-6);
    const char* adev = std::string(sensor) == "gyro" ? "adev_dps" : "adev_g";
    for (const char* axis : {"x", "y", "z"}) {
      const json& la = l["axes"][axis][adev];
      const json& ca = c["axes"][axis][adev];
      ASSERT_EQ(la.size(), ca.size()) << axis;
      for (size_t k = 0; k < la.size(); ++k)
        EXPECT_NEAR(la[k].get<double>(), ca[k].get<double>(), 1e-6 * ca[k].get<double>());
      const json& t = l["terms"][axis];
      const char* key = std::string(sensor) == "gyro" ? "noise_density_dps_per_sqrt_hz"
                                                      : "noise_density_ug_per_sqrt_hz";
      const double truth = std::string(sensor) == "gyro" ? density_dps : density_g * 1e6;
      EXPECT_NEAR(t[key].get<double>(), truth, 4 * t[std::string(key) + "_std"].get<double>())
          << sensor << " " << axis;
    }
  }
}

}  // namespace
}  // namespace gyrocal
