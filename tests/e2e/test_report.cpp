// The calibration report of a simulated session: generated, every image valid and drawn,
// its numbers those of the session's JSON, and the page rendered by headless Chromium with
// content on its screenshot. And `noise --plot`.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/formats/plan_file.hpp"
#include "tests/support/cli_support.hpp"
#include "tests/support/fit_bench.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

using nlohmann::json;
using testing::TempDir;

using testing::gyrocal;

// A session of the seed's plan with a ten-minute static step, fitted.
std::string fitted_session(const TempDir& dir) {
  Plan plan = seed_plan();
  Step still = plan.steps.front();
  still.id = "still";
  still.role = StepRole::kStatic;
  still.duration_s = 600;
  plan.steps.push_back(still);
  testing::write_text(dir / "plan.toml", plan_to_toml(plan));
  const auto r = gyrocal("run --plan " + dir / "plan.toml" + " --session " + dir / "s");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return dir / "s";
}

// The value of the first `name="..."` attribute from `at` on (empty when there is none).
std::string attribute(const std::string& text, const std::string& name, size_t at = 0) {
  const std::string key = name + "=\"";
  const size_t begin = text.find(key, at);
  if (begin == std::string::npos) return {};
  const size_t end = text.find('"', begin + key.size());
  return text.substr(begin + key.size(), end - begin - key.size());
}

std::vector<std::string> svgs_of(const std::string& html) {
  std::vector<std::string> out;
  for (size_t at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at + 1)) {
    const size_t end = html.find("</svg>", at);
    out.push_back(html.substr(at, end == std::string::npos ? std::string::npos : end + 6 - at));
  }
  return out;
}

TEST(Report, EveryPlotIsDrawnAndEveryNumberIsTheSessionsJson) {
  TempDir dir;
  const std::string session = fitted_session(dir);
  // The session's own plots: the device's history (shared by the tests' runs) left out.
  const auto r =
      gyrocal("report --session " + session + " -o " + dir / "report.html" + " --no-history");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = testing::read_text(dir / "report.html");
  EXPECT_EQ(html.find("Problems making this report"), std::string::npos);
  EXPECT_EQ(html.find("<img"), std::string::npos) << "images are inline: one self-contained file";
  // The device in words, as the wizard's start screen says it, not its JSON.
  EXPECT_NE(html.find("50 Hz declared; gyro, accelerometer, magnetometer, temperature; full "
                      "scale ±2000 °/s"),
            std::string::npos);
  EXPECT_EQ(html.find("full_scale_dps"), std::string::npos);
  // Two fit plots, the accelerometer's gravity per pose and the magnetometer's field, a
  // spectrum and a trace per step, the static step's Allan deviation and its accelerometer's,
  // and the bias against temperature.
  const auto svgs = svgs_of(html);
  EXPECT_EQ(svgs.size(), 2u + 2u + 2u * 10u + 2u + 1u);
  EXPECT_NE(html.find("<h2>Accelerometer and magnetometer</h2>"), std::string::npos);
  EXPECT_NE(html.find("accelerometer: each pose's static window, raw and calibrated"),
            std::string::npos);
  EXPECT_NE(html.find("magnetometer: the field's magnitude at every kept reading"),
            std::string::npos);
  EXPECT_NE(html.find("the accelerometer's Allan deviation"), std::string::npos);
  for (const std::string& svg : svgs) {
    EXPECT_EQ(attribute(svg, "width"), "900") << svg.substr(0, 200);
    EXPECT_GE(std::stoi("0" + attribute(svg, "height")), 300) << svg.substr(0, 200);
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << "a whole SVG document";
    // Not blank: past the axes, the plots' own groups draw marks (points, curves, bands).
    const size_t plots = svg.find("gnuplot_plot_1");
    ASSERT_NE(plots, std::string::npos) << "no plot drawn: " << svg.substr(0, 300);
    const std::string drawn = svg.substr(plots);
    int marks = 0;
    for (const char* mark : {"<use", "<path", "<polygon"})
      for (size_t at = drawn.find(mark); at != std::string::npos; at = drawn.find(mark, at + 1))
        ++marks;
    EXPECT_GE(marks, 3) << "a plot without data drawn: " << svg.substr(0, 300);
  }
  // The parameters' numbers are the stored fit's, to the last digit.
  const json fit = json::parse(testing::read_text(session + "/session.json"))["fit"];
  // A parameter's row: its value's and its standard error's data-value attributes.
  auto value_of = [&](const std::string& param) {
    const size_t row = html.find("data-param=\"" + param + "\"");
    EXPECT_NE(row, std::string::npos) << param;
    const size_t first = html.find("data-value=", row);
    return std::make_pair(std::stod(attribute(html, "data-value", row)),
                          std::stod(attribute(html, "data-value", first + 1)));
  };
  for (int i = 0; i < 3; ++i) {
    const auto [gain, gain_std] = value_of(fmt::format("gain {}", "xyz"[i]));
    EXPECT_EQ(gain, fit["gain"][i].get<double>());
    EXPECT_EQ(gain_std, fit["std"]["gain"][i].get<double>());
    const auto [bias, bias_std] = value_of(fmt::format("bias_dps {}", "xyz"[i]));
    EXPECT_EQ(bias, fit["bias_dps"][i].get<double>());
    EXPECT_EQ(bias_std, fit["std"]["bias_dps"][i].get<double>());
  }
  for (const char* a : {"yz", "zy", "xz", "zx", "xy", "yx"})
    EXPECT_EQ(value_of(std::string("alpha_rad ") + a).first, fit["alpha_rad"][a].get<double>());
  EXPECT_NE(html.find(fit["verdict"]["status"].get<std::string>()), std::string::npos);
  // The verdict box reads the verdict's precision: a row per group, ok or beyond.
  for (const char* group : {"gain", "alpha", "bias"}) {
    const size_t row = html.find(std::string("data-group=\"") + group + "\"");
    ASSERT_NE(row, std::string::npos) << group;
    const std::string state =
        fit["verdict"]["precision"][group]["ok"].get<bool>() ? ">ok<" : ">beyond tolerance<";
    const std::string tr = html.substr(row, html.find("</tr>", row) - row);
    EXPECT_NE(tr.find(state), std::string::npos) << tr;
  }
}

// The report reads the stored fit through one typed reader: a fit with a key missing is named
// by its path with what to do, and an older session's fit is fitted again, never indexed blind.
TEST(Report, AStoredFitWithAKeyMissingIsNamedNotIndexed) {
  TempDir dir;
  const std::string session = fitted_session(dir);
  json doc = json::parse(testing::read_text(session + "/session.json"));
  doc["fit"]["residual"].erase("chi2");
  testing::write_text(session + "/session.json", doc.dump());
  const auto r = gyrocal("report --session " + session + " -o " + dir / "r.html");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("its stored fit is damaged: fit.residual.chi2 is missing"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("`gyrocal fit --session " + session + "` fits its steps again"),
            std::string::npos)
      << r.err;
  ASSERT_EQ(gyrocal("fit --session " + session).exit_code, 0);
  EXPECT_EQ(gyrocal("report --session " + session + " -o " + dir / "r.html").exit_code, 0);
}

TEST(Report, HeadlessChromiumRendersItWithContent) {
  TempDir dir;
  const std::string session = fitted_session(dir);
  ASSERT_EQ(gyrocal("report --session " + session + " -o " + dir / "report.html").exit_code, 0);
  const auto shot = testing::run_command(
      "chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --user-data-dir=" +
      dir / "profile" + " --window-size=1100,2600 --screenshot=" + dir / "shot.png" + " file://" +
      dir / "report.html");
  ASSERT_TRUE(std::filesystem::exists(dir / "shot.png")) << "chromium: " << shot.err;
  const auto content = testing::run_command("python3 " + std::string(GYROCAL_SOURCE_DIR) +
                                            "/tests/tools/png_content.py " + dir / "shot.png");
  ASSERT_EQ(content.exit_code, 0) << content.err;
  std::istringstream in(content.out);
  int width = 0, height = 0;
  double inked = 0, coloured = 0;
  in >> width >> height >> inked >> coloured;
  EXPECT_EQ(width, 1100);
  EXPECT_EQ(height, 2600);
  EXPECT_GT(inked, 0.03) << "the page is almost blank";
  EXPECT_GT(coloured, 0.001) << "no coloured plot lines or verdict on the page";
}

TEST(Report, AnUnfittedSessionIsRefusedWithWhatToDo) {
  TempDir dir;
  ASSERT_EQ(gyrocal("capture --session " + dir / "s" + " --step x-z-0").exit_code, 0);
  const auto r = gyrocal("report --session " + dir / "s" + " -o " + dir / "r.html");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("gyrocal fit --session"), std::string::npos) << r.err;
}

TEST(NoisePlot, TheAllanDeviationIsDrawnIntoAnSvgFile) {
  TempDir dir;
  const std::string session = fitted_session(dir);
  const auto r = gyrocal("noise " + session + "/steps/still.csv --plot " + dir / "adev.svg");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string svg = testing::read_text(dir / "adev.svg");
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("Allan deviation"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
}

}  // namespace
}  // namespace gyrocal
