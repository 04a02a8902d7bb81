// The other tools' files (io/export/: px4_params, ardupilot_params, openvins_yaml,
// imucal_json), read back as each tool reads them (tests/support/target_files.hpp) and applied
// by each tool's own formula to readings of many drawn units, against gyrocal's correction:
// equal where the target holds the whole calibration, and within the cost the file states
// where it does not — a bound that is also reached. The readers are first shown to read the
// tools' own files (lines of QGC's PX4MockLink.params and ArduPilot's copter.parm).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "core/base/units.hpp"
#include "core/fit/accel_fit.hpp"
#include "core/model/model.hpp"
#include "io/export/ardupilot_params.hpp"
#include "io/export/dropped_terms.hpp"
#include "io/export/imucal_json.hpp"
#include "io/export/openvins_yaml.hpp"
#include "io/export/px4_params.hpp"
#include "tests/support/target_files.hpp"

namespace gyrocal {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// A consumer unit as it leaves the factory: gains within 5 %, angles within 1°, a gyro offset
// of tens of °/s, an accelerometer's of up to 0.2 g, hard iron several times the Earth's field
// and soft iron up to 20 %.
struct Unit {
  CalibrationParams gyro;
  AccelParams accel;
  Matrix3d soft_iron;
  Vector3d hard_iron_ut;
  double field_ut = 48;
};

Unit draw_unit(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Unit unit;
  for (int a = 0; a < 3; ++a) {
    unit.gyro.gain[a] = 1 + 0.05 * u(rng);
    unit.gyro.bias_dps[a] = 30 * u(rng);
    unit.accel.gain[a] = 1 + 0.05 * u(rng);
    unit.accel.bias_g[a] = 0.2 * u(rng);
    unit.hard_iron_ut[a] = 150 * u(rng);
  }
  for (double* angle : {&unit.gyro.alpha_rad.yz, &unit.gyro.alpha_rad.zy, &unit.gyro.alpha_rad.xz,
                        &unit.gyro.alpha_rad.zx, &unit.gyro.alpha_rad.xy, &unit.gyro.alpha_rad.yx})
    *angle = 0.017 * u(rng);
  unit.accel.alpha_yz_rad = 0.017 * u(rng);
  unit.accel.alpha_zy_rad = 0.017 * u(rng);
  unit.accel.alpha_zx_rad = 0.017 * u(rng);
  Matrix3d s = Matrix3d::Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) s(i, j) = s(j, i) = (i == j ? 1 : 0) + 0.1 * u(rng);
  unit.soft_iron = s / std::cbrt(s.determinant());  // symmetric, det 1
  return unit;
}

TargetCalibration calibration_of(const Unit& unit) {
  TargetCalibration c;
  c.generated_at = "2026-12-25T00:00:00Z";
  c.gyrocal_version = "test";
  c.source = "sim";
  c.session = "/tmp/session";
  c.rate_hz = 200;
  c.gyro.sensitivity = sensitivity_matrix(unit.gyro);
  c.gyro.bias_dps = unit.gyro.bias_dps;
  AccelForExport a;
  a.sensitivity = unit.accel.sensitivity();
  a.bias_g = unit.accel.bias_g;
  c.accel = a;
  MagForExport m;
  m.soft_iron = unit.soft_iron;
  m.hard_iron_ut = unit.hard_iron_ut;
  m.field_ut = unit.field_ut;
  c.mag = m;
  NoiseForExport n;
  n.gyro_density_dps = 0.01;
  n.gyro_walk_dps = 1e-4;
  n.accel_density_g = 1e-4;
  n.accel_walk_g = 1e-6;
  n.measured_on = "step still";
  c.noise = n;
  return c;
}

Vector3d random_direction(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized();
}

// What gyrocal's correction gives for a reading, per sensor, in gyrocal's units.
Vector3d gyrocal_rate(const TargetCalibration& c, const Vector3d& raw_dps) {
  return c.gyro.sensitivity.inverse() * (raw_dps - c.gyro.bias_dps);
}
Vector3d gyrocal_force(const TargetCalibration& c, const Vector3d& raw_g) {
  return c.accel->sensitivity.inverse() * (raw_g - c.accel->bias_g);
}
Vector3d gyrocal_field(const TargetCalibration& c, const Vector3d& raw_ut) {
  return c.mag->soft_iron.inverse() * (raw_ut - c.mag->hard_iron_ut);
}

// The first number after `prefix` in one of the notes.
double stated(const std::vector<std::string>& notes, const std::string& prefix) {
  for (const std::string& n : notes)
    if (const size_t at = n.find(prefix); at != std::string::npos)
      return std::stod(n.substr(at + prefix.size()));
  ADD_FAILURE() << "no note says " << prefix;
  return 0;
}

// The readers read the tools' own files: QGC's (custom-example/src/comm/PX4MockLink.params in
// mavlink/qgroundcontrol, its first rows) and ArduPilot's (Tools/autotest/default_params/
// copter.parm, its first rows: a tab and spaces as separators).
TEST(TargetFiles, TheReadersReadTheToolsOwnFiles) {
  const std::string qgc =
      "# Onboard parameters for Vehicle 1\n#\n# Stack: PX4 Pro\n# Vehicle: Multi-Rotor\n"
      "# Version: 1.7.2 dev\n# Git Revision: 1cd0ca9c6cdded48\n#\n"
      "# Vehicle-Id Component-Id Name Value Type\n"
      "1\t1\tBAT_A_PER_V\t15.391030311584472656\t9\n"
      "1\t1\tCAL_ACC0_ID\t1376264\t6\n"
      "1\t1\tCAL_ACC0_XOFF\t0.001000000047497451\t9\n";
  const auto params = testing::read_qgc_params(qgc);
  ASSERT_EQ(params.size(), 3u);
  EXPECT_EQ(params.at("CAL_ACC0_ID").type, 6);
  EXPECT_EQ(params.at("CAL_ACC0_XOFF").value, "0.001000000047497451");
  EXPECT_EQ(qgc_real32(0.001), "0.001000000047497451");  // QGC's own digits for 0.001f
  EXPECT_EQ(qgc_real32(15.391030311584472656), "15.391030311584472656");
  const auto parm = testing::read_parm(
      "FRAME_TYPE\t0\nFS_THR_ENABLE   1\nCOMPASS_OFS_X   5\nCOMPASS_OFS_Z   -18\n# a comment\n");
  EXPECT_EQ(parm.at("FRAME_TYPE"), 0);
  EXPECT_EQ(parm.at("COMPASS_OFS_Z"), -18);
}

TEST(Px4Params, AppliedAsPx4AppliesThemAgreeWithGyrocalWithinWhatTheyDrop) {
  std::mt19937 rng(7);
  for (int n = 0; n < 200; ++n) {
    const TargetCalibration c = calibration_of(draw_unit(rng));
    Px4Options options;
    options.gyro_id = 1310988;
    options.accel_id = 1310996;
    options.mag_id = 396825;
    auto file = px4_parameters(c, options);
    ASSERT_TRUE(file.ok()) << file.error().message;
    const auto p = testing::read_qgc_params(file->text);
    const auto real = [&](const std::string& name) {
      EXPECT_EQ(p.at(name).type, 9) << name;
      EXPECT_EQ(p.at(name).value.size() - p.at(name).value.find('.') - 1, 18u) << name;
      return std::stod(p.at(name).value);
    };
    ASSERT_EQ(p.at("CAL_GYRO0_ID").type, 6);
    EXPECT_EQ(p.at("CAL_GYRO0_ID").value, "1310988");
    EXPECT_EQ(p.at("CAL_ACC0_ID").value, "1310996");
    EXPECT_EQ(p.at("CAL_MAG0_ID").value, "396825");
    const Vector3d gyro_off(real("CAL_GYRO0_XOFF"), real("CAL_GYRO0_YOFF"), real("CAL_GYRO0_ZOFF"));
    const Vector3d acc_off(real("CAL_ACC0_XOFF"), real("CAL_ACC0_YOFF"), real("CAL_ACC0_ZOFF"));
    const Vector3d acc_scale(real("CAL_ACC0_XSCALE"), real("CAL_ACC0_YSCALE"),
                             real("CAL_ACC0_ZSCALE"));
    const Vector3d mag_off(real("CAL_MAG0_XOFF"), real("CAL_MAG0_YOFF"), real("CAL_MAG0_ZOFF"));
    Matrix3d s;
    s << real("CAL_MAG0_XSCALE"), real("CAL_MAG0_XODIAG"), real("CAL_MAG0_YODIAG"),
        real("CAL_MAG0_XODIAG"), real("CAL_MAG0_YSCALE"), real("CAL_MAG0_ZODIAG"),
        real("CAL_MAG0_YODIAG"), real("CAL_MAG0_ZODIAG"), real("CAL_MAG0_ZSCALE");
    const double gyro_cost = stated(file->notes, "leaves up to ") / 100;  // a fraction
    const double accel_cost_g = stated(file->notes, "its angles leaves up to ") / 1000;
    double gyro_worst = 0, accel_worst = 0;
    for (int k = 0; k < 50; ++k) {
      // The gyro at the plan's rate in any direction: PX4 computes raw − OFF (rad/s).
      const Vector3d w = random_direction(rng) * c.gyro.rate_dps;
      const Vector3d raw = c.gyro.sensitivity * w + c.gyro.bias_dps;
      const Vector3d px4 = raw * kRadPerDeg - gyro_off;
      const double err = (px4 * kDegPerRad - gyrocal_rate(c, raw)).norm() / c.gyro.rate_dps;
      EXPECT_LE(err, gyro_cost * 1.01 + 1e-6);
      gyro_worst = std::max(gyro_worst, err);
      // The accelerometer at 1 g: (raw − OFF) ⊙ SCALE, m/s².
      const Vector3d f = random_direction(rng);
      const Vector3d raw_g = c.accel->sensitivity * f + c.accel->bias_g;
      const Vector3d px4_f = (raw_g * kMps2PerG - acc_off).cwiseProduct(acc_scale);
      const double err_g = (px4_f / kMps2PerG - gyrocal_force(c, raw_g)).norm();
      EXPECT_LE(err_g, accel_cost_g * 1.01 + 1e-6);
      accel_worst = std::max(accel_worst, err_g);
      // The magnetometer, in gauss: S·(raw − OFF), the whole of gyrocal's correction.
      const Vector3d m = random_direction(rng) * c.mag->field_ut;
      const Vector3d raw_ut = c.mag->soft_iron * m + c.mag->hard_iron_ut;
      const Vector3d px4_m = s * (raw_ut / 100 - mag_off) * 100;
      EXPECT_LT((px4_m - gyrocal_field(c, raw_ut)).norm(), 2e-5 * (raw_ut.norm() + 50));
    }
    // The stated cost is the worst case: fifty random directions come near it.
    EXPECT_GT(gyro_worst, 0.5 * gyro_cost);
    EXPECT_GT(accel_worst, 0.3 * accel_cost_g);
  }
}

// With nothing to drop (no gains, no misalignment), PX4's correction is gyrocal's to float32.
TEST(Px4Params, AnIdealUnitIsCorrectedExactly) {
  std::mt19937 rng(3);
  Unit unit = draw_unit(rng);
  unit.gyro.gain.setOnes();
  unit.gyro.alpha_rad = {};
  unit.accel.alpha_yz_rad = unit.accel.alpha_zy_rad = unit.accel.alpha_zx_rad = 0;
  const TargetCalibration c = calibration_of(unit);
  auto file = px4_parameters(c, {.gyro_id = 1, .accel_id = 2, .mag_id = 3});
  ASSERT_TRUE(file.ok());
  EXPECT_NE(file->notes.front().find("up to 0 %"), std::string::npos) << file->notes.front();
  const auto p = testing::read_qgc_params(file->text);
  for (int a = 0; a < 3; ++a) {
    const char axis = "XYZ"[a];
    EXPECT_NEAR(std::stod(p.at(fmt::format("CAL_GYRO0_{}OFF", axis)).value),
                c.gyro.bias_dps[a] * kRadPerDeg, 1e-7);
    EXPECT_NEAR(std::stod(p.at(fmt::format("CAL_ACC0_{}SCALE", axis)).value),
                1 / c.accel->sensitivity(a, a), 1e-7);
  }
}

TEST(Px4Params, RefusesAFileWithoutTheDeviceIds) {
  std::mt19937 rng(1);
  const TargetCalibration c = calibration_of(draw_unit(rng));
  auto none = px4_parameters(c, {});
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("--device-id"), std::string::npos);
  Px4Options no_mag_id;
  no_mag_id.gyro_id = 1;
  no_mag_id.accel_id = 2;
  auto no_mag = px4_parameters(c, no_mag_id);
  ASSERT_FALSE(no_mag.ok());
  EXPECT_NE(no_mag.error().message.find("magnetometer"), std::string::npos);
  Px4Options fifth = no_mag_id;
  fifth.mag_id = 3;
  fifth.instance = 4;
  auto instance = px4_parameters(c, fifth);
  EXPECT_FALSE(instance.ok());
}

TEST(ArdupilotParams, AppliedAsArduPilotAppliesThemAgreeWithGyrocalWithinWhatTheyDrop) {
  std::mt19937 rng(11);
  for (int n = 0; n < 200; ++n) {
    const TargetCalibration c = calibration_of(draw_unit(rng));
    auto file = ardupilot_parameters(c, n % 3);
    ASSERT_TRUE(file.ok()) << file.error().message;
    const auto p = testing::read_parm(file->text);
    const std::string i = n % 3 == 0 ? "" : std::to_string(n % 3 + 1);
    const auto v = [&](const std::string& name) {
      EXPECT_TRUE(p.count(name)) << name;
      return p.count(name) ? p.at(name) : 0.0;
    };
    const auto three = [&](const std::string& head, const std::string& tail) {
      return Vector3d(v(head + "X" + tail), v(head + "Y" + tail), v(head + "Z" + tail));
    };
    const Vector3d gyroffs = three("INS_GYR" + i + "OFFS_", "");
    const Vector3d accoffs = three("INS_ACC" + i + "OFFS_", "");
    const Vector3d accscal = three("INS_ACC" + i + "SCAL_", "");
    const std::string compass = i.empty() ? "" : i;
    const Vector3d ofs(v("COMPASS_OFS" + compass + "_X"), v("COMPASS_OFS" + compass + "_Y"),
                       v("COMPASS_OFS" + compass + "_Z"));
    const Vector3d dia(v("COMPASS_DIA" + compass + "_X"), v("COMPASS_DIA" + compass + "_Y"),
                       v("COMPASS_DIA" + compass + "_Z"));
    const Vector3d odi(v("COMPASS_ODI" + compass + "_X"), v("COMPASS_ODI" + compass + "_Y"),
                       v("COMPASS_ODI" + compass + "_Z"));
    Matrix3d mat;  // AP_Compass_Backend::correct_field
    mat << dia.x(), odi.x(), odi.y(), odi.x(), dia.y(), odi.z(), odi.y(), odi.z(), dia.z();
    const double gyro_cost = stated(file->notes, "leaves up to ") / 100;
    const double accel_cost_g = stated(file->notes, "its angles leaves up to ") / 1000;
    for (int k = 0; k < 50; ++k) {
      const Vector3d w = random_direction(rng) * c.gyro.rate_dps;
      const Vector3d raw = c.gyro.sensitivity * w + c.gyro.bias_dps;
      const Vector3d ap = raw * kRadPerDeg - gyroffs;  // _rotate_and_correct_gyro
      EXPECT_LE((ap * kDegPerRad - gyrocal_rate(c, raw)).norm() / c.gyro.rate_dps,
                gyro_cost * 1.01 + 1e-7);
      const Vector3d f = random_direction(rng);
      const Vector3d raw_g = c.accel->sensitivity * f + c.accel->bias_g;
      const Vector3d ap_f = (raw_g * kMps2PerG - accoffs).cwiseProduct(accscal);
      EXPECT_LE((ap_f / kMps2PerG - gyrocal_force(c, raw_g)).norm(), accel_cost_g * 1.01 + 1e-7);
      // The compass in milligauss: M·(raw + OFS), the offsets added.
      const Vector3d m = random_direction(rng) * c.mag->field_ut;
      const Vector3d raw_ut = c.mag->soft_iron * m + c.mag->hard_iron_ut;
      const Vector3d ap_m = mat * (raw_ut * 10 + ofs) / 10;
      EXPECT_LT((ap_m - gyrocal_field(c, raw_ut)).norm(), 1e-5 * (raw_ut.norm() + 50));
    }
  }
}

TEST(ArdupilotParams, NamesValuesOutsideItsRanges) {
  std::mt19937 rng(5);
  TargetCalibration c = calibration_of(draw_unit(rng));
  c.mag->hard_iron_ut = Vector3d(120, -10, 5);  // 1200 mG: beyond COMPASS_OFS's ±400
  c.accel->bias_g = Vector3d(0.5, 0, 0);        // 4.9 m/s²: beyond INS_ACCOFFS's ±3.5
  auto file = ardupilot_parameters(c);
  ASSERT_TRUE(file.ok());
  bool compass = false, offset = false;
  for (const std::string& n : file->notes) {
    compass = compass || n.find("COMPASS_OFS_X = -1200") != std::string::npos;
    offset = offset || n.find("INS_ACCOFFS_X = 4.9") != std::string::npos;
  }
  EXPECT_TRUE(compass && offset);
  EXPECT_NE(file->text.find("# COMPASS_OFS_X = -1200"), std::string::npos);
}

TEST(OpenvinsYaml, AppliedAsOpenvinsAppliesItEqualsGyrocalsCorrection) {
  std::mt19937 rng(13);
  for (int n = 0; n < 200; ++n) {
    TargetCalibration c = calibration_of(draw_unit(rng));
    auto file = openvins_imu_chain(c);
    ASSERT_TRUE(file.ok()) << file.error().message;
    const std::string& t = file->text;
    ASSERT_EQ(t.rfind("%YAML:1.0\n", 0), 0u);
    const Matrix3d tw = testing::yaml_matrix(t, "Tw"), rw = testing::yaml_matrix(t, "R_IMUtoGYRO");
    const Matrix3d ta = testing::yaml_matrix(t, "Ta"), ra = testing::yaml_matrix(t, "R_IMUtoACC");
    const Matrix3d tg = testing::yaml_matrix(t, "Tg");
    // The kalibr model keeps the lower triangles: nothing above them.
    for (const Matrix3d* m : {&tw, &ta})
      EXPECT_EQ(m->triangularView<Eigen::StrictlyUpper>().toDenseMatrix().norm(), 0.0);
    for (const Matrix3d* r : {&rw, &ra}) {
      EXPECT_LT((r->transpose() * *r - Matrix3d::Identity()).norm(), 1e-10);
      EXPECT_NEAR(r->determinant(), 1, 1e-10);
    }
    EXPECT_EQ(tg.norm(), 0.0);
    EXPECT_NEAR(testing::yaml_number(t, "gyroscope_noise_density"), 0.01 * kRadPerDeg, 1e-9);
    EXPECT_NEAR(testing::yaml_number(t, "accelerometer_noise_density"), 1e-4 * kMps2PerG, 1e-9);
    EXPECT_EQ(testing::yaml_number(t, "update_rate"), 200);
    for (int k = 0; k < 20; ++k) {
      // Propagator: w = R_GYROtoIMU·Dw·(w_m − b_g − Tg·a), a = R_ACCtoIMU·Da·(a_m − b_a), the
      // biases OpenVINS's own (here gyrocal's).
      const Vector3d w = random_direction(rng) * 200, f = random_direction(rng);
      const Vector3d raw = c.gyro.sensitivity * w + c.gyro.bias_dps;
      const Vector3d raw_g = c.accel->sensitivity * f + c.accel->bias_g;
      const Vector3d a_i = ra.transpose() * ta.inverse() * (raw_g - c.accel->bias_g);
      const Vector3d w_i =
          rw.transpose() * tw.inverse() * (raw - c.gyro.bias_dps - tg * a_i * kMps2PerG);
      EXPECT_LT((w_i - gyrocal_rate(c, raw)).norm(), 1e-8);
      EXPECT_LT((a_i - gyrocal_force(c, raw_g)).norm(), 1e-10);
    }
  }
}

TEST(OpenvinsYaml, CarriesTheGSensitivityAndRefusesWithoutNoise) {
  std::mt19937 rng(17);
  TargetCalibration c = calibration_of(draw_unit(rng));
  Matrix3d g = Matrix3d::Zero();
  g(2, 0) = 0.05;  // °/s per g
  c.gyro.g_sensitivity_dps_per_g = g;
  auto file = openvins_imu_chain(c);
  ASSERT_TRUE(file.ok());
  EXPECT_NEAR(testing::yaml_matrix(file->text, "Tg")(2, 0), 0.05 * kRadPerDeg / kMps2PerG, 1e-15);
  EXPECT_NE(file->text.find("differ from gyrocal's by Tg·a, up to 0.05 °/s"), std::string::npos);
  c.noise.reset();
  c.noise_absent = "no still step";
  auto refused = openvins_imu_chain(c);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("no still step"), std::string::npos);
}

TEST(ImucalJson, AppliedAsImucalAppliesItEqualsGyrocalsCorrection) {
  std::mt19937 rng(19);
  for (int n = 0; n < 200; ++n) {
    const TargetCalibration c = calibration_of(draw_unit(rng));
    auto file = imucal_calibration(c);
    ASSERT_TRUE(file.ok()) << file.error().message;
    const nlohmann::ordered_json j = nlohmann::ordered_json::parse(file->text);
    // The keys imucal's to_json writes, in its order; the type load_calibration_info knows.
    std::vector<std::string> keys;
    for (const auto& [key, value] : j.items()) keys.push_back(key);
    EXPECT_EQ(keys, (std::vector<std::string>{
                        "acc_unit", "gyr_unit", "from_acc_unit", "from_gyr_unit", "comment", "K_a",
                        "R_a", "b_a", "K_g", "R_g", "K_ga", "b_g", "cal_type", "_format_version"}));
    EXPECT_EQ(j["cal_type"], "Turntable");
    EXPECT_EQ(j["_format_version"], "2.0.0");
    const auto m = [&](const char* key) {
      Matrix3d out;
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) out(r, k) = j[key][r][k].get<double>();
      return out;
    };
    const auto v = [&](const char* key) {
      return Vector3d(j[key][0].get<double>(), j[key][1].get<double>(), j[key][2].get<double>());
    };
    const Matrix3d k_a = m("K_a"), r_a = m("R_a"), k_g = m("K_g"), r_g = m("R_g"), k_ga = m("K_ga");
    for (const Matrix3d* r : {&r_a, &r_g})
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(r->row(i).norm(), 1, 1e-12);  // imucal's rows
    for (int k = 0; k < 20; ++k) {
      // FerrarisCalibrationInfo._calibrate_acc / _calibrate_gyr: acc in m/s², gyr in °/s.
      const Vector3d w = random_direction(rng) * 200, f = random_direction(rng);
      const Vector3d raw = c.gyro.sensitivity * w + c.gyro.bias_dps;
      const Vector3d raw_g = c.accel->sensitivity * f + c.accel->bias_g;
      const Vector3d acc = r_a.inverse() * k_a.inverse() * (raw_g - v("b_a"));
      const Vector3d gyr = r_g.inverse() * k_g.inverse() * (raw - k_ga * acc - v("b_g"));
      EXPECT_LT((acc / kMps2PerG - gyrocal_force(c, raw_g)).norm(), 1e-10);
      EXPECT_LT((gyr - gyrocal_rate(c, raw)).norm(), 1e-8);
    }
  }
}

TEST(ImucalJson, RefusesASessionWithoutTheAccelerometer) {
  std::mt19937 rng(23);
  TargetCalibration c = calibration_of(draw_unit(rng));
  c.accel.reset();
  c.accel_absent = "no accelerometer channel";
  auto refused = imucal_calibration(c);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("no accelerometer channel"), std::string::npos);
}

// A sensor whose verdict is not trustworthy is marked in the file, as the C header marks it.
TEST(TargetFiles, AnUntrustworthySensorIsMarkedInEveryFile) {
  std::mt19937 rng(29);
  TargetCalibration c = calibration_of(draw_unit(rng));
  c.mag->trust = {false, {"hard iron ±0.9 µT, beyond 1 % of the field"}};
  const std::string mark =
      "magnetometer: NOT trustworthy (exported with --force): hard iron ±0.9 µT";
  EXPECT_NE(px4_parameters(c, {.gyro_id = 1, .accel_id = 2, .mag_id = 3})->text.find(mark),
            std::string::npos);
  EXPECT_NE(ardupilot_parameters(c)->text.find(mark), std::string::npos);
  EXPECT_NE(openvins_imu_chain(c)->text.find(mark), std::string::npos);
  EXPECT_NE(imucal_calibration(c)->text.find(mark), std::string::npos);
}

}  // namespace
}  // namespace gyrocal
