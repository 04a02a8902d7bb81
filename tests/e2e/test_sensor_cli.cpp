// The accelerometer and the magnetometer calibrated from the gyro's own session, end to end:
// `run --json` recovers the simulator's truths within the reported errors, the exported
// header's gyrocal_accel_apply and gyrocal_mag_apply, compiled as C99 and as C++17, give the
// JSON's corrections, and a session without the channels says why it has neither.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include <cmath>
#include <optional>
#include <sstream>

#include "io/sources/sim_config.hpp"
#include "tests/support/cli_support.hpp"

namespace gyrocal {
namespace {

using nlohmann::json;

Eigen::Vector3d vec(const json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

Eigen::Matrix3d mat(const json& j) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = j.at(r).at(c).get<double>();
  return m;
}

json run_json(const testing::TempDir& dir, const std::string& source) {
  const auto run =
      testing::gyrocal("run --source " + source + " --session " + dir / "s" + " --json");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  return json::parse(run.out);
}

TEST(SensorCli, RunRecoversTheSimulatorsAccelerometerAndMagnetometer) {
  testing::TempDir dir;
  const json doc = run_json(dir, "sim,seed=21");
  const SimConfig truth;
  const json& a = doc.at("accelerometer");
  ASSERT_FALSE(a.is_null()) << doc.at("accelerometer_note");
  EXPECT_TRUE(a.at("verdict").at("trustworthy").get<bool>()) << a.at("verdict").dump();
  const Eigen::Vector3d gain = vec(a.at("gain")), gain_std = vec(a.at("std").at("gain"));
  const Eigen::Vector3d bias = vec(a.at("bias_g")), bias_std = vec(a.at("std").at("bias_g"));
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(gain[i] - truth.accel_truth.gain[i]), 4 * gain_std[i]) << i;
    EXPECT_LT(std::abs(bias[i] - truth.accel_truth.bias_g[i]), 4 * bias_std[i]) << i;
  }
  const json& m = doc.at("magnetometer");
  ASSERT_FALSE(m.is_null()) << doc.at("magnetometer_note");
  EXPECT_TRUE(m.at("verdict").at("trustworthy").get<bool>()) << m.at("verdict").dump();
  EXPECT_NEAR(m.at("noise").get<double>(), truth.mag_noise_ut, 0.05 * truth.mag_noise_ut);
  const Eigen::Vector3d h = vec(m.at("hard_iron")), h_std = vec(m.at("std").at("hard_iron"));
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(h[i] - truth.mag_offset_ut[i]), 4 * h_std[i]) << i;
  // The fit's S has determinant 1; the simulator's scale goes into the field's magnitude.
  const double scale = std::cbrt(truth.mag_soft_iron.determinant());
  const Eigen::Matrix3d s = mat(m.at("soft_iron")), s_std = mat(m.at("std").at("soft_iron"));
  for (int r = 0; r < 3; ++r)
    for (int c = r; c < 3; ++c)
      EXPECT_LT(std::abs(s(r, c) - truth.mag_soft_iron(r, c) / scale), 4 * s_std(r, c)) << r << c;
  const double field = std::hypot(truth.mag_horizontal_ut, truth.mag_vertical_ut) * scale;
  EXPECT_LT(std::abs(m.at("field_norm").get<double>() - field),
            4 * m.at("std").at("field_norm").get<double>());
}

// The cube 5 cm from the platter's axis: turning, the accelerometer feels 0.06 g toward it
// (3.6° of apparent tilt). The static windows, before the platter starts, are gravity alone:
// every pose check passes on them and the accelerometer's truth is recovered as on the axis.
TEST(SensorCli, OffTheAxisTheStaticWindowsKeepThePullOutOfPoseAndFit) {
  testing::TempDir dir;
  const json doc = run_json(dir, "sim,seed=22,radius_m=0.05");
  for (const json& step : doc.at("steps")) {
    EXPECT_EQ(step.at("checks").at("pose").at("status"), "pass")
        << step.at("id") << ": " << step.at("checks").at("pose").at("reason");
  }
  const SimConfig truth;
  const json& a = doc.at("accelerometer");
  ASSERT_FALSE(a.is_null()) << doc.at("accelerometer_note");
  const Eigen::Vector3d gain = vec(a.at("gain")), gain_std = vec(a.at("std").at("gain"));
  const Eigen::Vector3d bias = vec(a.at("bias_g")), bias_std = vec(a.at("std").at("bias_g"));
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(gain[i] - truth.accel_truth.gain[i]), 4 * gain_std[i]) << i;
    EXPECT_LT(std::abs(bias[i] - truth.accel_truth.bias_g[i]), 4 * bias_std[i]) << i;
  }
  // The rotating steps' own accelerometer means carry the pull: 0.06 g across up.
  const json session = json::parse(testing::read_text(dir / "s/session.json"));
  const json& first = session.at("steps").at(0);
  const Eigen::Vector3d turning = vec(first.at("capture").at("accel_mean_g"));
  const Eigen::Vector3d still = vec(first.at("static_window").at("accel_mean_g"));
  EXPECT_NEAR((turning - still).norm(), 0.062, 0.004);
}

const std::vector<Eigen::Vector3d> kAccelReadings = {{0.01, -0.005, 1.02}, {-0.98, 0.2, 0.1}};
const std::vector<Eigen::Vector3d> kMagReadings = {{30.5, -12.25, 40}, {-20, 8, -33.5}};

// With `temp_c`, the accelerometer's readings through gyrocal_accel_apply_temp at that
// temperature as well, after the others.
std::string apply_program(std::optional<double> temp_c = std::nullopt) {
  std::ostringstream s;
  s << std::showpoint << "#include <stdio.h>\n#include \"calibration.h\"\nint main(void) {\n";
  s << "  static const float accel[][3] = {";
  for (const auto& r : kAccelReadings) s << "{" << r[0] << "f, " << r[1] << "f, " << r[2] << "f},";
  s << "};\n  static const float mag[][3] = {";
  for (const auto& r : kMagReadings) s << "{" << r[0] << "f, " << r[1] << "f, " << r[2] << "f},";
  s << "};\n  unsigned i;\n  float out[3];\n"
       "  for (i = 0; i < 2; ++i) {\n    gyrocal_accel_apply(accel[i], out);\n"
       "    printf(\"%.9g %.9g %.9g\\n\", out[0], out[1], out[2]);\n  }\n"
       "  for (i = 0; i < 2; ++i) {\n    gyrocal_mag_apply(mag[i], out);\n"
       "    printf(\"%.9g %.9g %.9g\\n\", out[0], out[1], out[2]);\n  }\n";
  if (temp_c)
    s << "  for (i = 0; i < 2; ++i) {\n    gyrocal_accel_apply_temp(accel[i], " << *temp_c
      << "f, out);\n    printf(\"%.9g %.9g %.9g\\n\", out[0], out[1], out[2]);\n  }\n";
  s << "  return 0;\n}\n";
  return s.str();
}

// The header's functions, compiled as C99 and as C++17 in `dir` (calibration.h there), give
// `want`, in the order apply_program prints them.
void expect_header_gives(const testing::TempDir& dir, const std::string& program,
                         const std::vector<Eigen::Vector3d>& want) {
  for (const auto& [file, compiler] :
       {std::pair{"apply.c", std::string(GYROCAL_C_COMPILER) + " -std=c99"},
        std::pair{"apply.cpp", std::string(GYROCAL_CXX_COMPILER) + " -std=c++17"}}) {
    testing::write_text(dir / file, program);
    const auto build = testing::run_command(compiler + " -Wall -Wextra -Werror -pedantic -I" +
                                            dir.path() + " " + dir / file + " -o " + dir / "apply");
    ASSERT_EQ(build.exit_code, 0) << build.err;
    const auto run = testing::run_command(dir / "apply");
    ASSERT_EQ(run.exit_code, 0);
    std::istringstream lines(run.out);
    for (const Eigen::Vector3d& w : want) {
      Eigen::Vector3d got;
      lines >> got[0] >> got[1] >> got[2];
      EXPECT_LE((got - w).cwiseAbs().maxCoeff(), 2e-6 * std::max(1.0, w.cwiseAbs().maxCoeff()))
          << file << ": " << got.transpose() << " vs " << w.transpose();
    }
  }
}

// The turntable motor's magnet (sim keys motor_field_ut, motor_rotor_ut): its field fixed in the
// room, of a direction of its own where each placement puts the cube, sets each step's circle
// on a sphere of its own, off the others' ellipsoid; its rotor's, turning at the motor's speed
// while the platter turns, scatters the readings about the ellipsoid more than the static window
// shows them scattering. Either way the magnetometer is not trustworthy and the verdict says
// which steps and why; a rotor of a little over the noise passes.
TEST(SensorCli, TheMotorsMagnetIsNamedInTheMagnetometersVerdict) {
  struct Case {
    std::string keys, reason;
    const char* flag;
    bool named;
  };
  for (const Case& c :
       {Case{"motor_field_ut=3", "sit off the ellipsoid", "off_ellipsoid", true},
        Case{"motor_rotor_ut=3", "not a circle within its noise", "not_a_circle", true},
        Case{"motor_rotor_ut=0.2", "", "not_a_circle", false}}) {
    SCOPED_TRACE(c.keys);
    testing::TempDir dir;
    const json doc = run_json(dir, "sim,seed=21," + c.keys);
    const json& m = doc.at("magnetometer");
    ASSERT_FALSE(m.is_null()) << doc.at("magnetometer_note");
    EXPECT_EQ(m.at("verdict").at("trustworthy").get<bool>(), !c.named) << m.at("verdict").dump();
    int flagged = 0;
    for (const json& circle : m.at("residual").at("circles")) {
      flagged += circle.at(c.flag).get<bool>();
      EXPECT_GT(circle.at("still_noise").get<double>(), 0.3);  // the static window's: 0.4 µT
    }
    if (c.named) {
      EXPECT_GE(flagged, 5);
      EXPECT_NE(m.at("verdict").at("reasons").dump().find(c.reason), std::string::npos)
          << m.at("verdict").dump();
    } else {
      EXPECT_EQ(flagged, 0);
    }
  }
}

// The gyro's g-sensitivity from the static windows (sim keys g_sens_ij): recovered within its
// interval and told from 0 where the simulator has it; not told from 0 where it has none. The
// text report says which.
TEST(SensorCli, TheGyrosGSensitivityIsMeasuredFromTheStaticWindows) {
  testing::TempDir dir;
  Eigen::Matrix3d truth = Eigen::Matrix3d::Zero();
  truth(0, 0) = 0.05, truth(1, 2) = -0.03, truth(2, 1) = 0.04;
  // The gyro's own fit, which does not model G, sees it at the still step and says so (exit 3).
  const auto run = testing::gyrocal(
      "run --source sim,seed=21,g_sens_xx=0.05,g_sens_yz=-0.03,g_sens_zy=0.04 --session " +
      dir / "s" + " --json");
  EXPECT_EQ(run.exit_code, 3) << run.err;
  const json doc = json::parse(run.out);
  const json& g = doc.at("gyro_g_sensitivity");
  ASSERT_FALSE(g.is_null()) << doc.at("gyro_g_sensitivity_note");
  EXPECT_TRUE(g.at("significant").get<bool>());
  EXPECT_EQ(g.at("dof").get<int>(), g.at("windows").get<int>() - 5);  // the drift fitted too
  const Eigen::Matrix3d value = mat(g.at("g_dps_per_g")), sd = mat(g.at("std_dps_per_g"));
  const double t95 = g.at("t95").get<double>();
  int outside = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      EXPECT_LT(std::abs(value(i, j) - truth(i, j)), 4 * sd(i, j)) << i << j;
      outside += std::abs(value(i, j) - truth(i, j)) > t95 * sd(i, j);
    }
  EXPECT_LE(outside, 2);
  testing::TempDir plain;
  const json none = run_json(plain, "sim,seed=21");
  ASSERT_FALSE(none.at("gyro_g_sensitivity").is_null());
  EXPECT_FALSE(none.at("gyro_g_sensitivity").at("significant").get<bool>());
  const auto text = testing::gyrocal("fit --session " + plain / "s");
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("gyro g-sensitivity: largest"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("not told from 0"), std::string::npos) << text.out;
}

TEST(SensorCli, TheHeadersApplyFunctionsGiveTheJsonsCorrections) {
  testing::TempDir dir;
  const json doc = run_json(dir, "sim,seed=22");
  const auto header = testing::gyrocal("export --session " + dir / "s" + " --format header");
  ASSERT_EQ(header.exit_code, 0) << header.err;
  testing::write_text(dir / "calibration.h", header.out);
  const json& a = doc.at("accelerometer");
  const json& m = doc.at("magnetometer");
  ASSERT_FALSE(a.is_null());
  ASSERT_FALSE(m.is_null());
  std::vector<Eigen::Vector3d> want;
  for (const auto& r : kAccelReadings)
    want.push_back(mat(a.at("correction_matrix")) * (r - vec(a.at("bias_g"))));
  for (const auto& r : kMagReadings)
    want.push_back(mat(m.at("soft_iron")).inverse() * (r - vec(m.at("hard_iron"))));
  expect_header_gives(dir, apply_program(), want);
  EXPECT_EQ(header.out.find("gyrocal_accel_apply_temp"), std::string::npos)
      << "the session spans 0.75 degC: no temperature model";
}

// The default plan's steps, then all of them again ("-warm"): the same poses at a later
// temperature, as a plan file in `dir`.
std::string twice_plan_file(const testing::TempDir& dir) {
  const auto shown = testing::gyrocal("plan show");
  EXPECT_EQ(shown.exit_code, 0) << shown.err;
  const size_t first = shown.out.find("[[step]]");
  std::string again = shown.out.substr(first);
  for (size_t at = 0; (at = again.find("id = \"", at)) != std::string::npos;) {
    at = again.find('"', at + 6);
    again.insert(at, "-warm");
  }
  testing::write_text(dir / "twice.toml", shown.out + "\n" + again);
  return dir / "twice.toml";
}

// A session warming up 6 °C (sim temp_rate_c_per_h=6 over the plan captured twice) with an
// accelerometer whose bias follows the temperature: its slope is fitted, recovered within the
// reported errors and judged with the bias; the header's gyrocal_accel_apply_temp gives the
// JSON's correction at another temperature. One warm-up through the default plan ties the
// slope to the poses' directions: the verdict asks for the poses again at another temperature;
// the default session, 0.75 °C, says it spans too little.
TEST(SensorCli, TheAccelerometersBiasFollowsTheTemperatureWhereThePosesTellTheSlope) {
  testing::TempDir dir;
  const Eigen::Vector3d truth(1e-3, -8e-4, 1.2e-3);
  const auto run = testing::gyrocal(
      "run --source sim,seed=21,temp_rate_c_per_h=6,accel_tc_x=1e-3,accel_tc_y=-8e-4,"
      "accel_tc_z=1.2e-3 --plan " +
      twice_plan_file(dir) + " --session " + dir / "s" + " --json");
  ASSERT_LE(run.exit_code, 3) << run.err;
  const json doc = json::parse(run.out);
  const json& a = doc.at("accelerometer");
  ASSERT_FALSE(a.is_null()) << doc.at("accelerometer_note");
  EXPECT_TRUE(a.at("verdict").at("trustworthy").get<bool>()) << a.at("verdict").dump();
  const json& t = a.at("temperature");
  ASSERT_FALSE(t.is_null()) << a.at("temperature_note");
  EXPECT_EQ(a.at("residual").at("dof").get<int>(),
            static_cast<int>(a.at("residual").at("poses").size()) - 12);
  const Eigen::Vector3d slope = vec(t.at("bias_slope_g_per_c"));
  const Eigen::Vector3d slope_std = vec(t.at("bias_slope_std_g_per_c"));
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(slope[i] - truth[i]), 4 * slope_std[i]) << i;
    EXPECT_LT(slope_std[i], std::abs(truth[i]) / 3) << i;
  }
  // The simulator's bias is its value at temp_start_c (24 °C); the fit's, at its T0.
  const double t0 = t.at("reference_c").get<double>();
  const SimConfig sim;
  const Eigen::Vector3d bias = vec(a.at("bias_g")), bias_std = vec(a.at("std").at("bias_g"));
  for (int i = 0; i < 3; ++i)
    EXPECT_LT(std::abs(bias[i] - (sim.accel_truth.bias_g[i] + truth[i] * (t0 - 24))),
              4 * bias_std[i])
        << i;
  const auto text = testing::gyrocal("fit --session " + dir / "s");
  EXPECT_NE(text.out.find("  bias against temperature: largest slope"), std::string::npos)
      << text.out;

  const auto header = testing::gyrocal("export --session " + dir / "s" + " --format header");
  ASSERT_EQ(header.exit_code, 0) << header.err;
  testing::write_text(dir / "calibration.h", header.out);
  const double temp_c = t0 + 3;
  std::vector<Eigen::Vector3d> want;
  for (const auto& r : kAccelReadings) want.push_back(mat(a.at("correction_matrix")) * (r - bias));
  const json& m = doc.at("magnetometer");
  for (const auto& r : kMagReadings)
    want.push_back(mat(m.at("soft_iron")).inverse() * (r - vec(m.at("hard_iron"))));
  for (const auto& r : kAccelReadings)
    want.push_back(mat(a.at("correction_matrix")) * (r - bias - slope * (temp_c - t0)));
  expect_header_gives(dir, apply_program(temp_c), want);

  testing::TempDir ramp;
  const auto once = testing::gyrocal("run --source sim,seed=21,temp_rate_c_per_h=12 --session " +
                                     ramp / "s" + " --json");
  ASSERT_LE(once.exit_code, 3) << once.err;
  const json once_doc = json::parse(once.out);
  const json& tied = once_doc.at("accelerometer");
  EXPECT_FALSE(tied.at("temperature").is_null());
  EXPECT_FALSE(tied.at("verdict").at("trustworthy").get<bool>());
  EXPECT_NE(tied.at("verdict").dump().find("capture the same poses again at another temperature"),
            std::string::npos)
      << tied.at("verdict").dump();

  testing::TempDir plain;
  const json none = run_json(plain, "sim,seed=21");
  EXPECT_TRUE(none.at("accelerometer").at("temperature").is_null());
  EXPECT_EQ(none.at("accelerometer")
                .at("temperature_note")
                .get<std::string>()
                .rfind("not modelled: the static windows span 0.", 0),
            0u)
      << none.at("accelerometer").at("temperature_note");
}

TEST(SensorCli, ASessionWithoutTheChannelsSaysWhyAndKeepsTheGyro) {
  testing::TempDir dir;
  const json doc = run_json(dir, "sim,accel=0");
  EXPECT_TRUE(doc.at("trustworthy").get<bool>());
  EXPECT_TRUE(doc.at("accelerometer").is_null());
  EXPECT_NE(doc.at("accelerometer_note").get<std::string>().find("no accelerometer"),
            std::string::npos);
  EXPECT_FALSE(doc.at("magnetometer").is_null());
  const auto header = testing::gyrocal("export --session " + dir / "s" + " --format header");
  ASSERT_EQ(header.exit_code, 0) << header.err;
  EXPECT_NE(header.out.find("No accelerometer calibration: the source has no accelerometer"),
            std::string::npos);
  EXPECT_EQ(header.out.find("gyrocal_accel_apply"), std::string::npos);
  EXPECT_NE(header.out.find("gyrocal_mag_apply"), std::string::npos);

  // Without a magnetometer the gyro's gains rest on the nominal rpm (not trustworthy on the
  // default bench, exit 3); the document still says why there is no magnetometer's fit.
  testing::TempDir other;
  const auto run = testing::gyrocal("run --source sim,mag=0 --session " + other / "s" + " --json");
  const json no_mag = json::parse(run.out);
  EXPECT_TRUE(no_mag.at("magnetometer").is_null());
  EXPECT_NE(no_mag.at("magnetometer_note").get<std::string>().find("no magnetometer"),
            std::string::npos);
  EXPECT_FALSE(no_mag.at("accelerometer").is_null());
}

}  // namespace
}  // namespace gyrocal
