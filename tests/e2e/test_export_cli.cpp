// `gyrocal export --format px4 | ardupilot | openvins | imucal` on simulated sessions: each file
// read back as its tool reads it (tests/support/target_files.hpp) and applied by the tool's
// formula to the session's own raw samples (the simulator's), against gyrocal's correction as
// its JSON export gives it: equal, or within the cost the file states and prints; the verdict
// obeyed (exit 3 and nothing written for an untrustworthy sensor unless --force, and then
// marked); the options' errors named.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/exit/exit_code.hpp"
#include "core/base/units.hpp"
#include "tests/support/cli_support.hpp"
#include "tests/support/target_files.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using nlohmann::json;
using testing::gyrocal;
using testing::TempDir;

Matrix3d matrix_of(const json& j) {
  Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = j[r][c].get<double>();
  return m;
}
Vector3d vector_of(const json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

struct Reading {
  Vector3d gyro_dps, accel_g, mag_ut;
};

// Every tenth sample of the session's raw step files.
std::vector<Reading> raw_readings(const std::string& session) {
  std::vector<Reading> out;
  for (const auto& entry : std::filesystem::directory_iterator(session + "/steps")) {
    std::istringstream in(testing::read_text(entry.path().string()));
    std::string line;
    std::getline(in, line);  // t,gx,gy,gz,ax,ay,az,mx,my,mz,temp
    for (int n = 0; std::getline(in, line); ++n) {
      if (n % 10) continue;
      for (char& c : line)
        if (c == ',') c = ' ';
      std::istringstream f(line);
      double t;
      Reading r;
      f >> t >> r.gyro_dps[0] >> r.gyro_dps[1] >> r.gyro_dps[2] >> r.accel_g[0] >> r.accel_g[1] >>
          r.accel_g[2] >> r.mag_ut[0] >> r.mag_ut[1] >> r.mag_ut[2];
      out.push_back(r);
    }
  }
  return out;
}

// gyrocal's corrections, from its own JSON export.
struct Corrections {
  Matrix3d gyro_c, accel_c, mag_s;
  Vector3d gyro_b, accel_b, hard_iron;
};
Corrections corrections_of(const std::string& session) {
  const auto j = gyrocal("export --session " + session + " --format json");
  EXPECT_EQ(j.exit_code, 0) << j.err;
  const json d = json::parse(j.out);
  return {
      matrix_of(d["correction_matrix"]),         matrix_of(d["accelerometer"]["correction_matrix"]),
      matrix_of(d["magnetometer"]["soft_iron"]), vector_of(d["bias_dps"]),
      vector_of(d["accelerometer"]["bias_g"]),   vector_of(d["magnetometer"]["hard_iron"])};
}

// The first number after `prefix` in the text.
double number_after(const std::string& text, const std::string& prefix) {
  const size_t at = text.find(prefix);
  EXPECT_NE(at, std::string::npos) << prefix;
  return at == std::string::npos ? 0 : std::stod(text.substr(at + prefix.size()));
}

class ExportCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const auto run = gyrocal("run --source sim,seed=4 --session " + *dir_ / "s");
    ASSERT_EQ(run.exit_code, 0) << run.err;
    // A still record for OpenVINS's noise figures: 120 s of the simulated IMU, the plan's
    // still step made that long.
    std::string plan = gyrocal("plan show").out;
    const size_t at = plan.find("duration_s = 20", plan.find("id = \"static\""));
    ASSERT_NE(at, std::string::npos);
    plan.replace(at, 15, "duration_s = 120");
    testing::write_text(*dir_ / "long.toml", plan);
    const auto still = gyrocal("record --source sim,seed=4 --plan " + *dir_ / "long.toml" +
                               " --step static -o " + *dir_ / "still.csv");
    ASSERT_EQ(still.exit_code, 0) << still.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string session() { return *dir_ / "s"; }
  static TempDir* dir_;
};
TempDir* ExportCli::dir_ = nullptr;

TEST_F(ExportCli, Px4AppliedAsPx4AppliesItAgreesWithGyrocal) {
  const auto e = gyrocal("export --session " + session() +
                         " --format px4 --device-id gyro=2293768,accel=2293776,mag=396825 -o " +
                         *dir_ / "cal.params");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_NE(e.err.find("gyrocal: note: PX4 has no gyro scale nor misalignment"), std::string::npos)
      << e.err;
  const std::string text = testing::read_text(*dir_ / "cal.params");
  ASSERT_EQ(text.rfind("# Onboard parameters for Vehicle 1\n", 0), 0u);
  const auto p = testing::read_qgc_params(text);
  EXPECT_EQ(p.at("CAL_GYRO0_ID").value, "2293768");
  EXPECT_EQ(p.at("CAL_MAG0_ID").value, "396825");
  const auto v = [&](const std::string& name) { return std::stod(p.at(name).value); };
  const Corrections g = corrections_of(session());
  const double gyro_cost = number_after(text,
                                        "misalignment: dropping the gyro's gains and "
                                        "angles leaves up to ") /
                           100;
  const double accel_cost_g = number_after(text, "dropping its angles leaves up to ") / 1000;
  Matrix3d s;
  s << v("CAL_MAG0_XSCALE"), v("CAL_MAG0_XODIAG"), v("CAL_MAG0_YODIAG"), v("CAL_MAG0_XODIAG"),
      v("CAL_MAG0_YSCALE"), v("CAL_MAG0_ZODIAG"), v("CAL_MAG0_YODIAG"), v("CAL_MAG0_ZODIAG"),
      v("CAL_MAG0_ZSCALE");
  const std::vector<Reading> readings = raw_readings(session());
  ASSERT_GT(readings.size(), 1000u);
  for (const Reading& r : readings) {
    const Vector3d ours = g.gyro_c * (r.gyro_dps - g.gyro_b);
    const Vector3d px4 = (r.gyro_dps * kRadPerDeg -
                          Vector3d(v("CAL_GYRO0_XOFF"), v("CAL_GYRO0_YOFF"), v("CAL_GYRO0_ZOFF"))) *
                         kDegPerRad;
    ASSERT_LE((px4 - ours).norm(), gyro_cost * ours.norm() * 1.001 + 1e-4);
    const Vector3d f = g.accel_c * (r.accel_g - g.accel_b);
    const Vector3d px4_f = (r.accel_g * kMps2PerG -
                            Vector3d(v("CAL_ACC0_XOFF"), v("CAL_ACC0_YOFF"), v("CAL_ACC0_ZOFF")))
                               .cwiseProduct(Vector3d(v("CAL_ACC0_XSCALE"), v("CAL_ACC0_YSCALE"),
                                                      v("CAL_ACC0_ZSCALE"))) /
                           kMps2PerG;
    ASSERT_LE((px4_f - f).norm(), accel_cost_g * f.norm() * 1.001 + 1e-6);
    const Vector3d m = g.mag_s.inverse() * (r.mag_ut - g.hard_iron);
    const Vector3d px4_m =
        s *
        (r.mag_ut / 100 - Vector3d(v("CAL_MAG0_XOFF"), v("CAL_MAG0_YOFF"), v("CAL_MAG0_ZOFF"))) *
        100;
    ASSERT_LT((px4_m - m).norm(), 1e-4);
  }
}

TEST_F(ExportCli, ArdupilotAppliedAsArduPilotAppliesItAgreesWithGyrocal) {
  const auto e =
      gyrocal("export --session " + session() + " --format ardupilot -o " + *dir_ / "cal.parm");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const std::string text = testing::read_text(*dir_ / "cal.parm");
  const auto p = testing::read_parm(text);
  const Corrections g = corrections_of(session());
  const double gyro_cost = number_after(text, "angles leaves up to ") / 100;
  const double accel_cost_g = number_after(text, "dropping its angles leaves up to ") / 1000;
  Matrix3d mat;
  mat << p.at("COMPASS_DIA_X"), p.at("COMPASS_ODI_X"), p.at("COMPASS_ODI_Y"), p.at("COMPASS_ODI_X"),
      p.at("COMPASS_DIA_Y"), p.at("COMPASS_ODI_Z"), p.at("COMPASS_ODI_Y"), p.at("COMPASS_ODI_Z"),
      p.at("COMPASS_DIA_Z");
  const Vector3d ofs(p.at("COMPASS_OFS_X"), p.at("COMPASS_OFS_Y"), p.at("COMPASS_OFS_Z"));
  for (const Reading& r : raw_readings(session())) {
    const Vector3d ours = g.gyro_c * (r.gyro_dps - g.gyro_b);
    const Vector3d ap =
        (r.gyro_dps * kRadPerDeg -
         Vector3d(p.at("INS_GYROFFS_X"), p.at("INS_GYROFFS_Y"), p.at("INS_GYROFFS_Z"))) *
        kDegPerRad;
    ASSERT_LE((ap - ours).norm(), gyro_cost * ours.norm() * 1.001 + 1e-4);
    const Vector3d f = g.accel_c * (r.accel_g - g.accel_b);
    const Vector3d ap_f =
        (r.accel_g * kMps2PerG -
         Vector3d(p.at("INS_ACCOFFS_X"), p.at("INS_ACCOFFS_Y"), p.at("INS_ACCOFFS_Z")))
            .cwiseProduct(
                Vector3d(p.at("INS_ACCSCAL_X"), p.at("INS_ACCSCAL_Y"), p.at("INS_ACCSCAL_Z"))) /
        kMps2PerG;
    ASSERT_LE((ap_f - f).norm(), accel_cost_g * f.norm() * 1.001 + 1e-6);
    const Vector3d m = g.mag_s.inverse() * (r.mag_ut - g.hard_iron);
    ASSERT_LT((mat * (r.mag_ut * 10 + ofs) / 10 - m).norm(), 1e-5);  // milligauss, OFS added
  }
}

TEST_F(ExportCli, OpenvinsAndImucalAppliedAsTheyApplyThemEqualGyrocal) {
  const auto no_noise = gyrocal("export --session " + session() + " --format openvins");
  EXPECT_EQ(no_noise.exit_code, kExitBadInput);
  EXPECT_NE(no_noise.err.find("--noise-log"), std::string::npos) << no_noise.err;
  const auto ov = gyrocal("export --session " + session() + " --format openvins --noise-log " +
                          *dir_ / "still.csv" + " -o " + *dir_ / "kalibr_imu_chain.yaml");
  ASSERT_EQ(ov.exit_code, 0) << ov.err;
  const std::string yaml = testing::read_text(*dir_ / "kalibr_imu_chain.yaml");
  const Matrix3d tw = testing::yaml_matrix(yaml, "Tw"),
                 rw = testing::yaml_matrix(yaml, "R_IMUtoGYRO");
  const Matrix3d ta = testing::yaml_matrix(yaml, "Ta"),
                 ra = testing::yaml_matrix(yaml, "R_IMUtoACC");
  const Matrix3d tg = testing::yaml_matrix(yaml, "Tg");
  EXPECT_GT(testing::yaml_number(yaml, "gyroscope_noise_density"), 0);
  EXPECT_GT(testing::yaml_number(yaml, "accelerometer_noise_density"), 0);

  const auto im = gyrocal("export --session " + session() + " --format imucal");
  ASSERT_EQ(im.exit_code, 0) << im.err;
  const json j = json::parse(im.out);
  const Matrix3d k_a = matrix_of(j["K_a"]), r_a = matrix_of(j["R_a"]), k_g = matrix_of(j["K_g"]),
                 r_g = matrix_of(j["R_g"]), k_ga = matrix_of(j["K_ga"]);
  const Corrections g = corrections_of(session());
  for (const Reading& r : raw_readings(session())) {
    const Vector3d ours = g.gyro_c * (r.gyro_dps - g.gyro_b);
    const Vector3d f = g.accel_c * (r.accel_g - g.accel_b);
    // OpenVINS's Propagator, the biases its own (given gyrocal's here).
    const Vector3d a_i = ra.transpose() * ta.inverse() * (r.accel_g - g.accel_b);
    const Vector3d w_i =
        rw.transpose() * tw.inverse() * (r.gyro_dps - g.gyro_b - tg * a_i * kMps2PerG);
    ASSERT_LT((a_i - f).norm(), 1e-9);
    ASSERT_LT((w_i - ours).norm(), 1e-7 * (1 + ours.norm()));
    // imucal's calibrate: m/s² and °/s.
    const Vector3d acc = r_a.inverse() * k_a.inverse() * (r.accel_g - vector_of(j["b_a"]));
    const Vector3d gyr =
        r_g.inverse() * k_g.inverse() * (r.gyro_dps - k_ga * acc - vector_of(j["b_g"]));
    ASSERT_LT((acc / kMps2PerG - f).norm(), 1e-9);
    ASSERT_LT((gyr - ours).norm(), 1e-7 * (1 + ours.norm()));
  }
}

// The seed's nine steps leave the accelerometer untrustworthy (one hemisphere): nothing written
// and exit 3 unless it is left out or --force, and then the file marks it.
TEST_F(ExportCli, AnUntrustworthySensorIsExportedOnlyWithForce) {
  TempDir dir;
  ASSERT_EQ(gyrocal("run --plan seed --session " + dir / "s").exit_code, kExitUntrustworthy);
  const auto refused =
      gyrocal("export --session " + dir / "s" + " --format ardupilot -o " + dir / "cal.parm");
  EXPECT_EQ(refused.exit_code, kExitUntrustworthy);
  EXPECT_FALSE(std::filesystem::exists(dir / "cal.parm"));
  EXPECT_NE(refused.err.find("not trustworthy"), std::string::npos) << refused.err;
  const auto forced = gyrocal("export --session " + dir / "s" + " --format ardupilot --force -o " +
                              dir / "cal.parm");
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_NE(testing::read_text(dir / "cal.parm").find("NOT trustworthy (exported with --force)"),
            std::string::npos);
}

TEST_F(ExportCli, OptionsErrorsNameTheFix) {
  const auto no_id = gyrocal("export --session " + session() + " --format px4");
  EXPECT_EQ(no_id.exit_code, kExitBadInput);
  EXPECT_NE(no_id.err.find("--device-id"), std::string::npos) << no_id.err;
  const auto bad_id = gyrocal("export --session " + session() + " --format px4 --device-id gyro=x");
  EXPECT_EQ(bad_id.exit_code, kExitBadInput);
  EXPECT_NE(bad_id.err.find("'x' is not a device id"), std::string::npos) << bad_id.err;
  const auto bad_sensor =
      gyrocal("export --session " + session() + " --format imucal --sensors gyro,baro");
  EXPECT_EQ(bad_sensor.exit_code, kExitBadInput);
  EXPECT_NE(bad_sensor.err.find("'baro' is not a sensor"), std::string::npos) << bad_sensor.err;
  // The simulator's field is µT: read as gauss it is no Earth's field, and the offsets would be
  // a hundred times off.
  const auto unit = gyrocal("export --session " + session() +
                            " --format ardupilot --mag-unit gauss --no-history");
  EXPECT_EQ(unit.exit_code, kExitBadInput);
  EXPECT_NE(unit.err.find("not the Earth's"), std::string::npos) << unit.err;
  EXPECT_NE(unit.err.find("--mag-unit"), std::string::npos) << unit.err;
  // The gyro alone: the file carries no accelerometer and says why.
  const auto gyro_only =
      gyrocal("export --session " + session() + " --format px4 --device-id 7 --sensors gyro");
  ASSERT_EQ(gyro_only.exit_code, 0) << gyro_only.err;
  EXPECT_EQ(gyro_only.out.find("CAL_ACC0"), std::string::npos);
  EXPECT_NE(gyro_only.out.find("# No accelerometer parameters: left out (--sensors)"),
            std::string::npos);
}

}  // namespace
}  // namespace gyrocal
