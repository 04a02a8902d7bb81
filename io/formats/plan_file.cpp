#include "io/formats/plan_file.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <set>
#include <utility>
#include <vector>

#include "io/files/atomic_file.hpp"

namespace gyrocal {

namespace {

std::string at(const std::string& origin, const toml::node& node) {
  return origin + ":" + std::to_string(node.source().begin.line) + ": ";
}

Status only_keys(const toml::table& t, const std::set<std::string>& allowed,
                 const std::string& origin, const std::string& section) {
  for (const auto& [k, node] : t) {
    if (allowed.count(std::string(k.str()))) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    return bad_input(at(origin, node) + "unknown key '" + std::string(k.str()) + "' in " + section +
                     " (known: " + list + ")");
  }
  return ok_status();
}

Status read_number(const toml::table& t, const char* key, double& out, const std::string& origin) {
  const toml::node* n = t.get(key);
  if (!n) return ok_status();
  const auto v = n->value<double>();
  if (!v || n->is_boolean()) return bad_input(at(origin, *n) + key + " must be a number");
  out = *v;
  return ok_status();
}

Result<std::string> read_string(const toml::table& t, const char* key, const std::string& origin) {
  const toml::node* n = t.get(key);
  if (!n) return std::string();
  const auto v = n->value<std::string>();
  if (!v) return bad_input(at(origin, *n) + key + " must be a string");
  return *v;
}

// The [checks] keys, one name each, as in docs/checks.md.
const std::vector<std::pair<const char*, double CheckThresholds::*>>& check_fields() {
  static const std::vector<std::pair<const char*, double CheckThresholds::*>> fields = {
      {"settle_pct", &CheckThresholds::settle_pct},
      {"settle_max_s", &CheckThresholds::settle_max_s},
      {"rpm_window_s", &CheckThresholds::rpm_window_s},
      {"rpm_warn_pct", &CheckThresholds::rpm_warn_pct},
      {"rpm_fail_pct", &CheckThresholds::rpm_fail_pct},
      {"rpm_drift_warn_pct", &CheckThresholds::rpm_drift_warn_pct},
      {"rpm_nominal_warn_pct", &CheckThresholds::rpm_nominal_warn_pct},
      {"rpm_nominal_fail_pct", &CheckThresholds::rpm_nominal_fail_pct},
      {"rate_mismatch_warn_pct", &CheckThresholds::rate_mismatch_warn_pct},
      {"oscillation_warn_dps", &CheckThresholds::oscillation_warn_dps},
      {"oscillation_fail_dps", &CheckThresholds::oscillation_fail_dps},
      {"resolution_fail_factor", &CheckThresholds::resolution_fail_factor},
      {"pose_warn_deg", &CheckThresholds::pose_warn_deg},
      {"pose_fail_deg", &CheckThresholds::pose_fail_deg},
      {"pose_rate_fail_deg", &CheckThresholds::pose_rate_fail_deg},
  };
  return fields;
}

#define GYROCAL_TRY(expr)       \
  do {                          \
    Status s_ = (expr);         \
    if (!s_) return s_.error(); \
  } while (0)

Result<Step> parse_step(const toml::table& t, const std::string& origin, size_t index) {
  const std::string where = at(origin, t);
  GYROCAL_TRY(only_keys(t,
                        {"id", "principal", "secondary", "tilt_deg", "duration_s", "role", "rpm"},
                        origin, "[[step]] " + std::to_string(index + 1)));
  Step step;
  auto id = read_string(t, "id", origin);
  if (!id) return id.error();
  if (id->empty())
    return bad_input(where + "[[step]] " + std::to_string(index + 1) + " needs an id");
  step.id = *id;
  for (const auto& [key, axis] :
       {std::pair{"principal", &step.principal}, std::pair{"secondary", &step.secondary}}) {
    auto text = read_string(t, key, origin);
    if (!text) return text.error();
    if (text->empty())
      return bad_input(where + "step '" + step.id + "' needs " + key + " (x, y, z, -x, -y or -z)");
    const auto parsed = parse_axis(*text);
    if (!parsed)
      return bad_input(at(origin, *t.get(key)) + key + " '" + *text +
                       "' is not one of x, y, z, -x, -y, -z");
    *axis = *parsed;
  }
  GYROCAL_TRY(read_number(t, "tilt_deg", step.tilt_deg, origin));
  GYROCAL_TRY(read_number(t, "duration_s", step.duration_s, origin));
  auto role = read_string(t, "role", origin);
  if (!role) return role.error();
  if (!role->empty()) {
    const auto parsed = parse_step_role(*role);
    if (!parsed)
      return bad_input(at(origin, *t.get("role")) + "role '" + *role +
                       "' is not calibrate, validate or static");
    step.role = *parsed;
  }
  // A still record for the noise analysis: an hour, as the seed, unless the plan says otherwise.
  if (step.role == StepRole::kStatic && !t.contains("duration_s")) step.duration_s = 3600;
  if (t.contains("rpm")) {
    double rpm = 0;
    GYROCAL_TRY(read_number(t, "rpm", rpm, origin));
    step.rpm = rpm;
  }
  return step;
}

}  // namespace

Result<Plan> parse_plan(std::string_view text, const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    return bad_input(origin + ":" + std::to_string(e.source().begin.line) + ": " +
                     std::string(e.description()));
  }
  GYROCAL_TRY(only_keys(root, {"name", "turntable", "fit", "checks", "step"}, origin, "the plan"));
  Plan plan;
  plan.steps.clear();
  auto name = read_string(root, "name", origin);
  if (!name) return name.error();
  plan.name = name->empty() ? "unnamed" : *name;
  if (const toml::node* n = root.get("turntable")) {
    const toml::table* t = n->as_table();
    if (!t) return bad_input(at(origin, *n) + "turntable must be a table: [turntable]");
    GYROCAL_TRY(only_keys(*t, {"rpm", "direction", "rpm_std_pct", "placement_std_deg"}, origin,
                          "[turntable]"));
    GYROCAL_TRY(read_number(*t, "rpm", plan.turntable.rpm, origin));
    GYROCAL_TRY(read_number(*t, "rpm_std_pct", plan.turntable.rpm_std_pct, origin));
    GYROCAL_TRY(read_number(*t, "placement_std_deg", plan.turntable.placement_std_deg, origin));
    auto dir = read_string(*t, "direction", origin);
    if (!dir) return dir.error();
    if (!dir->empty()) {
      const auto parsed = parse_direction(*dir);
      if (!parsed)
        return bad_input(at(origin, *t->get("direction")) + "direction '" + *dir +
                         "' is not cw or ccw");
      plan.turntable.direction = *parsed;
    }
  }
  if (const toml::node* n = root.get("fit")) {
    const toml::table* t = n->as_table();
    if (!t) return bad_input(at(origin, *n) + "fit must be a table: [fit]");
    GYROCAL_TRY(only_keys(
        *t,
        {"p_value_min", "p_value_max", "accept_unchecked", "suspect_sigma", "temp_range_c",
         "use_static", "max_gain_std", "max_alpha_std_rad", "max_bias_std_dps"},
        origin, "[fit]"));
    GYROCAL_TRY(read_number(*t, "temp_range_c", plan.fit.temp_range_c, origin));
    for (const auto& [key, field] :
         {std::pair{"use_static", &FitThresholds::use_static},
          std::pair{"accept_unchecked", &FitThresholds::accept_unchecked}})
      if (const toml::node* u = t->get(key)) {
        const auto b = u->value_exact<bool>();
        if (!b) return bad_input(at(origin, *u) + key + " must be true or false");
        plan.fit.*field = *b;
      }
    GYROCAL_TRY(read_number(*t, "p_value_min", plan.fit.p_value_min, origin));
    GYROCAL_TRY(read_number(*t, "p_value_max", plan.fit.p_value_max, origin));
    GYROCAL_TRY(read_number(*t, "suspect_sigma", plan.fit.suspect_sigma, origin));
    for (const auto& [key, field] :
         {std::pair{"max_gain_std", &FitThresholds::max_gain_std},
          std::pair{"max_alpha_std_rad", &FitThresholds::max_alpha_std_rad},
          std::pair{"max_bias_std_dps", &FitThresholds::max_bias_std_dps}}) {
      GYROCAL_TRY(read_number(*t, key, plan.fit.*field, origin));
      if (t->get(key) && !(plan.fit.*field > 0))
        return bad_input(at(origin, *t->get(key)) + key + " must be positive");
    }
  }
  if (const toml::node* n = root.get("checks")) {
    const toml::table* t = n->as_table();
    if (!t) return bad_input(at(origin, *n) + "checks must be a table: [checks]");
    std::set<std::string> known;
    for (const auto& [key, field] : check_fields()) known.insert(key);
    known.insert("trim_to_line");
    known.insert("lsb_dps");
    if (const toml::node* u = t->get("lsb_dps")) {
      const auto v = u->value<double>();
      if (!v || u->is_boolean() || !(*v > 0))
        return bad_input(at(origin, *u) +
                         "lsb_dps must be a positive number of deg/s (the datasheet's "
                         "resolution), or left out when not known");
      plan.checks.lsb_dps = *v;
    }
    if (const toml::node* u = t->get("trim_to_line")) {
      const auto b = u->value_exact<bool>();
      if (!b) return bad_input(at(origin, *u) + "trim_to_line must be true or false");
      plan.checks.trim_to_line = *b;
    }
    GYROCAL_TRY(only_keys(*t, known, origin, "[checks]"));
    for (const auto& [key, field] : check_fields())
      GYROCAL_TRY(read_number(*t, key, plan.checks.*field, origin));
  }
  if (const toml::node* n = root.get("step")) {
    const toml::array* steps = n->as_array();
    if (!steps) return bad_input(at(origin, *n) + "steps are written as [[step]] tables");
    for (size_t i = 0; i < steps->size(); ++i) {
      const toml::table* t = (*steps)[i].as_table();
      if (!t) return bad_input(at(origin, (*steps)[i]) + "steps are written as [[step]] tables");
      auto step = parse_step(*t, origin, i);
      if (!step) return step.error();
      plan.steps.push_back(*step);
    }
  }
  Status valid = validate_plan(plan);
  if (!valid) return bad_input(origin + ": " + valid.error().message);
  return plan;
}

Result<Plan> load_plan(const std::string& path_or_default) {
  if (path_or_default == "default") return default_plan();
  auto text = read_file(path_or_default);
  if (!text)
    return Error{text.error().code, "plan " + path_or_default + ": " + text.error().message};
  return parse_plan(*text, path_or_default);
}

namespace {
// "key = value", then its comment in a column of its own.
std::string commented(const std::string& assignment, std::string_view comment) {
  return fmt::format("{:<28} # {}\n", assignment, comment);
}
}  // namespace

std::string plan_to_toml(const Plan& plan) {
  std::string s;
  s += "# gyrocal plan: the turntable, the steps to capture and the thresholds that judge them.\n";
  s += "# Format: docs/plan.md. Edit and pass with: gyrocal run --plan FILE\n";
  s += fmt::format("name = \"{}\"\n\n", plan.name);
  s += "[turntable]\n";
  s += commented(fmt::format("rpm = {}", plan.turntable.rpm),
                 "nominal speed; 33.333 rpm = 200 deg/s");
  s += commented(fmt::format("direction = \"{}\"", to_string(plan.turntable.direction)),
                 "seen from above; a record player turns cw");
  s += commented(fmt::format("rpm_std_pct = {}", plan.turntable.rpm_std_pct),
                 "uncertainty of a nominal or operator rpm, percent");
  s += commented(fmt::format("placement_std_deg = {}", plan.turntable.placement_std_deg),
                 "prior of the placement error per direction, one sigma (estimated by the fit)");
  s += "\n[fit]\n";
  s += commented(fmt::format("p_value_min = {}", plan.fit.p_value_min),
                 "a chi-square p-value below this is not trustworthy");
  s += commented(fmt::format("p_value_max = {}", plan.fit.p_value_max),
                 "above this, a warning: the noise is over-stated");
  s += commented(fmt::format("accept_unchecked = {}", plan.fit.accept_unchecked),
                 "accept a fit that nothing can check (no degree of freedom left)");
  s += commented(fmt::format("suspect_sigma = {}", plan.fit.suspect_sigma),
                 "leave-one-out residual that makes a step suspect");
  s += commented(fmt::format("temp_range_c = {}", plan.fit.temp_range_c),
                 "steps spanning this many degC: the bias is fitted against temperature");
  s += commented(fmt::format("use_static = {}", plan.fit.use_static),
                 "static steps' means enter the fit as zero-rate bias measurements");
  s += commented(fmt::format("max_gain_std = {}", plan.fit.max_gain_std),
                 "the standard errors to reach: beyond, a parameter is weak (plan check)");
  s += commented(fmt::format("max_alpha_std_rad = {}", plan.fit.max_alpha_std_rad), "radians");
  s += commented(fmt::format("max_bias_std_dps = {}", plan.fit.max_bias_std_dps), "deg/s");
  s += "\n";
  s += commented("[checks]", "live checks of every step: docs/checks.md");
  for (const auto& [key, field] : check_fields())
    s += fmt::format("{} = {}\n", key, plan.checks.*field);
  s += plan.checks.lsb_dps
           ? commented(fmt::format("lsb_dps = {}", *plan.checks.lsb_dps),
                       "the datasheet's resolution, deg/s")
           : commented("# lsb_dps = 0.0696", "not declared: the lattice is judged by the noise");
  s += commented(fmt::format("trim_to_line = {}", plan.checks.trim_to_line),
                 "average over whole periods of the strongest spectral line");
  for (const Step& step : plan.steps) {
    s += "\n[[step]]\n";
    s += fmt::format("id = \"{}\"\n", step.id);
    s += commented(fmt::format("principal = \"{}\"", step.principal.name()), "axis up");
    s += commented(fmt::format("secondary = \"{}\"", step.secondary.name()),
                   "axis the wedge tilts toward");
    s += fmt::format("tilt_deg = {}\n", step.tilt_deg);
    s += fmt::format("duration_s = {}\n", step.duration_s);
    s += commented(fmt::format("role = \"{}\"", to_string(step.role)),
                   "calibrate, validate or static");
    if (step.rpm) s += fmt::format("rpm = {}\n", *step.rpm);
  }
  return s;
}

}  // namespace gyrocal
