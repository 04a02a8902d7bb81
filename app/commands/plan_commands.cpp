#include "app/commands/plan_commands.hpp"

#include <fmt/format.h>

#include <iostream>
#include <sstream>

#include "app/cli/cli.hpp"
#include "io/formats/json_text.hpp"
#include "io/formats/plan_file.hpp"

namespace gyrocal {

namespace {

Result<int> placements_of(const std::string& list) {
  int bits = 0;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) {
    if (item == "seed")
      bits |= static_cast<int>(Placements::kSeed);
    else if (item == "flipped")
      bits |= static_cast<int>(Placements::kFlipped);
    else if (item == "static")
      bits |= static_cast<int>(Placements::kStatic);
    else
      return bad_input("--placements: '" + item + "' is not seed, flipped or static");
  }
  if (bits == 0) return bad_input("--placements: name at least one of seed, flipped, static");
  return bits;
}

// The largest std of a group of parameters (gains, angles, biases).
double worst(const ParamVector& std, int first, int count) {
  return std.segment(first, count).maxCoeff();
}

}  // namespace

int command_plan_check(const PlanCheckArgs& args) {
  auto plan = load_plan(args.plan);
  if (!plan) return fail(plan.error(), args.json);
  auto in = advisor_inputs(*plan, args.noise);
  if (!in) return fail(in.error(), args.json);
  auto p = predict_plan(*plan, in->prediction);
  if (!p) return fail(p.error(), args.json);
  if (args.json)
    std::cout << json_text(prediction_json(*plan, *in, *p));
  else
    std::cout << prediction_text(*plan, *in, *p);
  std::cout.flush();
  return kExitOk;
}

int command_plan_suggest(const PlanSuggestArgs& args) {
  auto base = load_plan(args.plan);
  if (!base) return fail(base.error());
  auto bits = placements_of(args.placements);
  if (!bits) return fail(bits.error());
  if (!(args.budget_min > 0))
    return fail(bad_input("--budget must be a positive number of minutes"));
  auto in = advisor_inputs(*base, args.noise);
  if (!in) return fail(in.error());
  auto s =
      suggest_plan(*base, in->prediction, args.budget_min * 60, *bits, args.step_s, args.setup_s);
  if (!s) return fail(s.error());
  std::cout << plan_to_toml(s->plan) << std::flush;
  const ParamVector& a = s->prediction.std;
  const ParamVector& b = s->default_prediction.std;
  std::cerr << fmt::format(
      "gyrocal: suggested {} steps of {:g} s ({:g} s to place each) within {:g} min; against the "
      "seed's nine steps in the same time (noise {:.3g} °/s/√Hz, placement {:.3g}°):\n",
      s->plan.steps.size(), args.step_s, args.setup_s, args.budget_min,
      in->prediction.noise_density_dps_per_sqrt_hz, in->prediction.placement_deg);
  for (const auto& [name, first, count, unit] :
       {std::tuple{"gains", 0, 3, ""}, std::tuple{"angles", 3, 6, " rad"},
        std::tuple{"biases", 9, 3, " °/s"}})
    std::cerr << fmt::format("  {:<7} worst std {:.2g}{} vs {:.2g}{}: {:.3g}× better\n", name,
                             worst(a, first, count), unit, worst(b, first, count), unit,
                             worst(b, first, count) / worst(a, first, count));
  return kExitOk;
}

}  // namespace gyrocal
