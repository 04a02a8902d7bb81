// End-to-end capture throughput: the procedure capturing one long step (statistics,
// magnetometer rate, raw file written and committed, session saved), from the simulator and
// from a replayed file, in samples per second on one core. The target is 5 million samples
// per second: a 1 h log at 1 kHz (s:3600) in under a second. max_rss_mb shows that memory does
// not grow with the capture's length.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <filesystem>

#include "app/procedure/procedure.hpp"
#include "io/formats/plan_file.hpp"

namespace gyrocal {
namespace {

namespace fs = std::filesystem;

std::string scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("gyrocal-bench-" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

std::string one_long_step_plan(const std::string& dir, double seconds) {
  Plan plan = default_plan();
  plan.name = "long";
  plan.steps.resize(1);
  plan.steps[0].id = "long";
  plan.steps[0].duration_s = seconds;
  const std::string path = dir + "/plan.toml";
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(plan_to_toml(plan).c_str(), f);
  std::fclose(f);
  return path;
}

double max_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

// state.range(0): seconds at 1 kHz; state.range(1): 1 for all channels, 0 for gyro only.
void capture_once(benchmark::State& state, const std::string& dir, const std::string& plan,
                  const std::string& source) {
  fs::remove_all(dir + "/session");
  ProcedureOptions options;
  options.session_dir = dir + "/session";
  options.plan = plan;
  options.source = source;
  auto procedure = Procedure::open(options);
  if (!procedure) {
    state.SkipWithError(procedure.error().message.c_str());
    return;
  }
  auto record = procedure->capture(0);
  if (!record) state.SkipWithError(record.error().message.c_str());
}

std::string sim_spec(bool all_channels) {
  return all_channels ? "sim,rate_hz=1000" : "sim,rate_hz=1000,accel=0,mag=0,temp=0";
}

void BM_RunSim(benchmark::State& state) {
  const std::string dir = scratch("sim");
  const double seconds = static_cast<double>(state.range(0));
  const std::string plan = one_long_step_plan(dir, seconds);
  for (auto _ : state) capture_once(state, dir, plan, sim_spec(state.range(1) != 0));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(seconds * 1000));
  state.counters["max_rss_mb"] = max_rss_mb();
  fs::remove_all(dir);
}
BENCHMARK(BM_RunSim)
    ->ArgsProduct({{60, 600, 3600}, {0, 1}})
    ->ArgNames({"s", "all"})
    ->Unit(benchmark::kMillisecond);

void BM_RunReplay(benchmark::State& state) {
  const std::string dir = scratch("replay");
  const double seconds = static_cast<double>(state.range(0));
  const std::string plan = one_long_step_plan(dir, seconds);
  capture_once(state, dir, plan, sim_spec(state.range(1) != 0));  // the recording to replay
  fs::rename(dir + "/session/steps", dir + "/recorded");
  for (auto _ : state) capture_once(state, dir, plan, "replay:" + dir + "/recorded");
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(seconds * 1000));
  state.counters["max_rss_mb"] = max_rss_mb();
  fs::remove_all(dir);
}
BENCHMARK(BM_RunReplay)
    ->ArgsProduct({{60, 600, 3600}, {0, 1}})
    ->ArgNames({"s", "all"})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gyrocal
