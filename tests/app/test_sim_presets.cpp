// Real sensors as they leave the factory: every simulator preset (sim,imu=NAME, docs/sources.md)
// draws a different unit per seed from its datasheet's envelope — gyro offsets of tens of °/s,
// accelerometer offsets of tens of mg, a hard iron several times the Earth's field — and the
// default plan on a correctly placed cube must pass every live check, end trustworthy for
// every sensor it has, and give intervals that cover each group's truth 95 ± 2.5 % of the
// time. A unit without a magnetometer measures no step's rate: its bench gives the turntable's
// speed from a tachometer (±0.05 %, drawn per run), as the plan's rpm_std_pct then says.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <array>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "app/procedure/procedure.hpp"
#include "core/base/units.hpp"
#include "core/fit/sensor_fits.hpp"
#include "io/formats/plan_file.hpp"
#include "io/session/sensor_inputs.hpp"
#include "io/sources/sim_config.hpp"
#include "io/sources/sim_presets.hpp"
#include "io/sources/source_spec.hpp"
#include "tests/support/smoke_set.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

constexpr int kRuns = testing::runs_for_build(40, 1);  // tests/support/smoke_set.hpp
constexpr int kMinRunsForCoverage = 20;
constexpr double kTachometerPct = 0.05;

// Per group: covered, counted.
struct Coverage {
  std::array<int, 9> covered{}, counted{};
  void add(size_t group, double value, double truth, double ci95) {
    ++counted.at(group);
    covered.at(group) += std::abs(value - truth) <= ci95;
  }
};
constexpr const char* kGroups[] = {"gyro gains",    "gyro angles",  "gyro biases",
                                   "accel gains",   "accel angles", "accel biases",
                                   "mag hard iron", "mag field",    "mag soft iron"};

struct Run {
  SimConfig unit;
  SessionData session;
  FitReport gyro;
  AccelResult accel;
  MagResult mag;
};

Result<Run> run_preset(const testing::TempDir& dir, const SimPreset& preset, int seed) {
  const std::string source =
      "sim,imu=" + std::string(preset.name) + ",seed=" + std::to_string(seed);
  auto spec = parse_source_spec(source);
  if (!spec) return spec.error();
  auto unit = sim_config_from_spec(*spec);
  if (!unit) return unit.error();
  Plan plan = default_plan();
  ProcedureOptions options;
  std::string name = preset.name;  // appended: GCC 12's -Wrestrict misfires on a concatenation
  name += "-" + std::to_string(seed);
  options.session_dir = dir / name;
  options.source = source;
  if (!unit->mag) {
    // The tachometer: the true speed, read to ±0.05 %.
    std::mt19937_64 rng(static_cast<uint64_t>(seed) * 7919 + 17);
    std::normal_distribution<double> error(0, kTachometerPct / 100);
    plan.turntable.rpm_std_pct = kTachometerPct;
    options.operator_rpm = plan.turntable.rpm * (1 + unit->rpm_error_pct / 100) * (1 + error(rng));
  }
  const std::string plan_path = dir / (name + ".toml");
  testing::write_text(plan_path, plan_to_toml(plan));
  options.plan = plan_path;
  auto procedure = Procedure::open(options);
  if (!procedure) return procedure.error();
  for (const size_t i : procedure->steps_to_capture()) {
    auto record = procedure->capture(i);
    if (!record) return record.error();
  }
  auto fit = procedure->fit();
  if (!fit) return fit.error();
  Run run{*unit, procedure->session().data(), *fit, {}, {}};
  const SensorInputs in = sensor_inputs(run.session);
  run.accel = calibrate_accelerometer(in, run.session.plan);
  run.mag = calibrate_magnetometer(in, run.session.plan);
  return run;
}

void count(const Run& r, Coverage& c) {
  const ParamVector truth = r.unit.truth.to_vector(), theta = r.gyro.params.to_vector();
  for (int k = 0; k < kParamCount; ++k)
    c.add(static_cast<size_t>(param_block(k)), theta[k], truth[k], r.gyro.ci95[k]);
  if (r.accel.fit) {
    const AccelVector t = r.unit.accel_truth.to_vector(), v = r.accel.fit->params.to_vector();
    for (int k = 0; k < kAccelParamCount; ++k)
      c.add(3 + static_cast<size_t>(k / 3), v[k], t[k], 1.96 * r.accel.fit->std_error[k]);
  }
  if (r.mag.fit) {
    const MagFit& f = *r.mag.fit;
    const double det = r.unit.mag_soft_iron.determinant(), scale = std::cbrt(det);
    const Eigen::Matrix3d soft = r.unit.mag_soft_iron / scale;
    const double field = std::hypot(r.unit.mag_horizontal_ut, r.unit.mag_vertical_ut) * scale;
    for (int k = 0; k < 3; ++k)
      c.add(6, f.calibration.hard_iron[k], r.unit.mag_offset_ut[k], 1.96 * f.hard_iron_std[k]);
    c.add(7, f.calibration.field_norm, field, 1.96 * f.field_norm_std);
    for (int a = 0; a < 3; ++a)
      for (int b = a; b < 3; ++b)
        c.add(8, f.calibration.soft_iron(a, b), soft(a, b), 1.96 * f.soft_iron_std(a, b));
  }
}

// Whole runs are slow (a fit's bootstrap p-value), so each preset gets kRuns, and the coverage
// that a group must hold, 95 ± 2.5 %, is asserted over every preset's runs pooled (about 800
// intervals a group: a sampling error of 0.8 %); each preset's own share is held within four
// of its sampling errors. For a longer look GYROCAL_PRESET_RUNS sets kRuns and GYROCAL_PRESET
// runs one preset alone.
int runs_per_preset() {
  if (const char* n = std::getenv("GYROCAL_PRESET_RUNS")) return std::max(1, std::atoi(n));
  return kRuns;
}
bool chosen(const SimPreset& preset) {
  const char* only = std::getenv("GYROCAL_PRESET");
  return only == nullptr || preset.name == std::string(only);
}

TEST(Presets, EveryRunPassesItsChecksIsTrustworthyAndItsIntervalsCover) {  // NOLINT
  testing::TempDir dir;
  const int runs = runs_per_preset();
  Coverage pooled;
  for (const SimPreset& preset : sim_presets()) {
    if (!chosen(preset)) continue;
    Coverage coverage;
    int untrusted = 0;
    for (int seed = 1; seed <= runs; ++seed) {
      auto run = run_preset(dir, preset, seed);
      ASSERT_TRUE(run.ok()) << preset.name << " seed " << seed << ": " << run.error().message;
      for (const StepRecord& s : run->session.steps) {
        EXPECT_EQ(s.status, StepStatus::kDone) << preset.name << " seed " << seed << " " << s.id;
        if (!s.checks) continue;
        for (const std::string& p : s.checks->problems()) {
          EXPECT_EQ(p.find(" fail:"), std::string::npos)
              << preset.name << " seed " << seed << " " << s.id << ": " << p;
        }
      }
      // Consistency condemns a few correct fits by design (p_value_min's 0.1 %, a leave-one-out
      // z beyond suspect_sigma): counted, and held to the default plan's share
      // (tests/app/test_default_plan.cpp); precision never fails.
      std::string reasons;
      for (const std::string& r : run->gyro.verdict.reasons) reasons += r + "; ";
      EXPECT_TRUE(run->gyro.verdict.precise)
          << preset.name << " seed " << seed << " gyro: " << reasons;
      if (!run->gyro.verdict.accepted) {
        ++untrusted;
        std::cout << preset.name << " seed " << seed << " gyro: " << reasons << "\n";
      }
      ASSERT_TRUE(run->accel.fit) << preset.name << " seed " << seed << ": "
                                  << run->accel.not_fitted;
      if (!run->accel.verdict.trustworthy) {
        ++untrusted;
        std::cout << preset.name << " seed " << seed << " accelerometer: "
                  << (run->accel.verdict.reasons.empty() ? "" : run->accel.verdict.reasons[0])
                  << "\n";
      }
      if (preset.mag_rate_hz > 0) {
        ASSERT_TRUE(run->mag.fit) << preset.name << " seed " << seed << ": " << run->mag.not_fitted;
        if (!run->mag.verdict.trustworthy) {
          ++untrusted;
          std::cout << preset.name << " seed " << seed << " magnetometer: "
                    << (run->mag.verdict.reasons.empty() ? "" : run->mag.verdict.reasons[0])
                    << "\n";
        }
      }
      count(*run, coverage);
      count(*run, pooled);
    }
    EXPECT_LE(untrusted, std::max(1, 8 * runs / 100))
        << preset.name << ": " << untrusted << " sensors not trustworthy in " << runs << " runs";
    if (runs < kMinRunsForCoverage) continue;
    std::string shares;
    for (size_t g = 0; g < coverage.counted.size(); ++g)
      if (coverage.counted[g] > 0)
        shares += std::string(" ") + kGroups[g] + " " +
                  std::to_string(100.0 * coverage.covered[g] / coverage.counted[g]).substr(0, 4) +
                  " %;";
    std::cout << preset.name << " over " << runs << " runs:" << shares << "\n";
    for (size_t g = 0; g < coverage.counted.size(); ++g) {
      if (coverage.counted[g] == 0) continue;
      const double share = static_cast<double>(coverage.covered[g]) / coverage.counted[g];
      EXPECT_NEAR(share, 0.95, 4 * std::sqrt(0.95 * 0.05 / coverage.counted[g]))
          << preset.name << ": " << kGroups[g] << " over " << runs << " runs";
    }
  }
  if (runs < kMinRunsForCoverage) return;
  // 95 ± 2.5 %, or four sampling errors where a group has too few intervals to tell 2.5 %.
  for (size_t g = 0; g < pooled.counted.size(); ++g) {
    if (pooled.counted[g] == 0) continue;
    const double share = static_cast<double>(pooled.covered[g]) / pooled.counted[g];
    const double sampling = std::sqrt(0.95 * 0.05 / pooled.counted[g]);
    EXPECT_NEAR(share, 0.95, std::max(0.025, 4 * sampling))
        << kGroups[g] << " over every preset (" << pooled.counted[g] << " intervals)";
  }
}

}  // namespace
}  // namespace gyrocal
