#include "io/formats/plan_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <optional>
#include <set>
#include <sstream>
#include <utility>
#include <variant>
#include <vector>

#include "io/files/atomic_file.hpp"
#include "io/formats/toml_text.hpp"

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

// The keys of a plan section, each spelled once: the reader allows and reads these, the writer
// writes them in this order with their comment (docs/plan.md, docs/checks.md).
template <class Section>
struct PlanKey {
  const char* name;
  std::variant<double Section::*, bool Section::*, Direction Section::*,
               std::optional<double> Section::*, std::vector<ParamBlock> Section::*>
      field;
  const char* comment = nullptr;  // none: written bare
  bool positive = false;          // a number that must be > 0 (an optional figure always is)
};

const std::vector<PlanKey<Turntable>>& turntable_keys() {
  static const std::vector<PlanKey<Turntable>> keys = {
      {"rpm", &Turntable::rpm, "nominal speed; 33.333 rpm = 200 deg/s"},
      {"direction", &Turntable::direction, "seen from above; a record player turns cw"},
      {"rpm_std_pct", &Turntable::rpm_std_pct, "uncertainty of a nominal or operator rpm, percent"},
      {"placement_std_deg", &Turntable::placement_std_deg,
       "prior of the placement error per direction, one sigma (estimated by the fit)"},
      {"static_window_s", &Turntable::static_window_s,
       "platter stopped at each placement, cube still: the accelerometer's pose, the gyro's bias"},
      {"gravity_mps2", &Turntable::gravity_mps2, "local gravity, m/s^2 (the accelerometer's)"},
  };
  return keys;
}

const std::vector<PlanKey<FitThresholds>>& fit_keys() {
  using F = FitThresholds;
  static const std::vector<PlanKey<F>> keys = {
      {"p_value_min", &F::p_value_min, "a chi-square p-value below this is not trustworthy"},
      {"p_value_max", &F::p_value_max, "above this, a warning: the noise is over-stated"},
      {"accept_unchecked", &F::accept_unchecked,
       "accept a fit that nothing can check (no degree of freedom left)"},
      {"suspect_sigma", &F::suspect_sigma, "leave-one-out residual that makes a step suspect"},
      {"max_pose_error_deg", &F::max_pose_error_deg,
       "a step's calibrated spin axis this far from its up axis: a crooked cube, a wrong wedge"},
      {"temp_range_c", &F::temp_range_c,
       "steps spanning this many degC: the bias is fitted against temperature"},
      {"use_static", &F::use_static,
       "static steps' means enter the fit as zero-rate bias measurements"},
      {"use_static_windows", &F::use_static_windows,
       "each rotating step's static window enters the fit as a bias measurement"},
      {"bias_rw_dps_per_sqrt_s", &F::bias_rw_dps_per_sqrt_s,
       "the bias's random walk between steps, deg/s/sqrt(s), where it cannot be estimated"},
      {"estimate_bias_rw", &F::estimate_bias_rw,
       "estimate it from the static windows and static steps (six or more)"},
      {F::key(ParamBlock::kGain), &F::max_gain_std,
       "the standard errors to reach: beyond, not trustworthy (precision)", true},
      {F::key(ParamBlock::kAlpha), &F::max_alpha_std_rad, "radians", true},
      {F::key(ParamBlock::kBias), &F::max_bias_std_dps, "deg/s", true},
      {"max_accel_bias_std_g", &F::max_accel_bias_std_g,
       "g: the accelerometer's biases (its gains and angles: the two above)", true},
      {"accept_weak", &F::accept_weak,
       "groups trustworthy beyond tolerance, marked weak: \"gain\", \"alpha\", \"bias\""},
  };
  return keys;
}

// The [checks] keys, one name each, as in docs/checks.md.
const std::vector<PlanKey<CheckThresholds>>& check_keys() {
  using C = CheckThresholds;
  static const std::vector<PlanKey<C>> keys = {
      {"settle_pct", &C::settle_pct},
      {"settle_max_s", &C::settle_max_s},
      {"rpm_window_s", &C::rpm_window_s},
      {"rpm_warn_pct", &C::rpm_warn_pct},
      {"rpm_fail_pct", &C::rpm_fail_pct},
      {"rpm_drift_warn_pct", &C::rpm_drift_warn_pct},
      {"rpm_nominal_warn_pct", &C::rpm_nominal_warn_pct},
      {"rpm_nominal_fail_pct", &C::rpm_nominal_fail_pct},
      {"rate_mismatch_warn_pct", &C::rate_mismatch_warn_pct},
      {"record_speed_match_pct", &C::record_speed_match_pct},
      {"record_speed_apart_pct", &C::record_speed_apart_pct},
      {"static_rate_fail_dps", &C::static_rate_fail_dps},
      {"stopped_rate_fraction", &C::stopped_rate_fraction},
      {"oscillation_warn_dps", &C::oscillation_warn_dps},
      {"oscillation_fail_dps", &C::oscillation_fail_dps},
      {"resolution_fail_factor", &C::resolution_fail_factor},
      {"pose_warn_deg", &C::pose_warn_deg},
      {"pose_fail_deg", &C::pose_fail_deg},
      {"pose_rate_fail_deg", &C::pose_rate_fail_deg},
      {"stillness_warn_g", &C::stillness_warn_g},
      {"stillness_fail_g", &C::stillness_fail_g},
      {"lsb_dps", &C::lsb_dps, "the datasheet's resolution, deg/s"},
      {"trim_to_line", &C::trim_to_line,
       "average over whole periods of the strongest spectral line"},
  };
  return keys;
}

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

// A list of parameter groups: ["gain", "alpha", "bias"], each at most once.
Status read_groups(const toml::node& n, const std::string& where, std::vector<ParamBlock>& out) {
  const toml::array* list = n.as_array();
  const std::string expected = " must be a list of groups: [\"gain\", \"alpha\", \"bias\"]";
  if (!list) return bad_input(where + expected);
  std::vector<ParamBlock> groups;
  for (const toml::node& item : *list) {
    const auto name = item.value_exact<std::string>();
    const auto group = name ? parse_param_block(*name) : std::nullopt;
    if (!group) return bad_input(where + expected);
    if (std::find(groups.begin(), groups.end(), *group) == groups.end()) groups.push_back(*group);
  }
  out = groups;
  return ok_status();
}

// One key's value from its node into the section, or why it cannot be.
template <class Section>
Status read_key(const toml::node& n, const PlanKey<Section>& key, Section& section,
                const std::string& origin) {
  const std::string where = at(origin, n) + key.name;
  return std::visit(Overloaded{
                        [&](double Section::*f) -> Status {
                          const auto v = n.value<double>();
                          if (!v || n.is_boolean()) return bad_input(where + " must be a number");
                          if (key.positive && !(*v > 0))
                            return bad_input(where + " must be positive");
                          section.*f = *v;
                          return ok_status();
                        },
                        [&](bool Section::*f) -> Status {
                          const auto b = n.value_exact<bool>();
                          if (!b) return bad_input(where + " must be true or false");
                          section.*f = *b;
                          return ok_status();
                        },
                        [&](Direction Section::*f) -> Status {
                          const auto text = n.value<std::string>();
                          if (!text) return bad_input(where + " must be a string");
                          const auto parsed = parse_direction(*text);
                          if (!parsed)
                            return bad_input(where + " '" + *text + "' is not cw or ccw");
                          section.*f = *parsed;
                          return ok_status();
                        },
                        [&](std::optional<double> Section::*f) -> Status {
                          const auto v = n.value<double>();
                          if (!v || n.is_boolean() || !(*v > 0))
                            return bad_input(where +
                                             " must be a positive number of deg/s (the datasheet's "
                                             "resolution), or left out when not known");
                          section.*f = *v;
                          return ok_status();
                        },
                        [&](std::vector<ParamBlock> Section::*f) -> Status {
                          return read_groups(n, where, section.*f);
                        },
                    },
                    key.field);
}

// A section table: only its keys, each read when present.
template <class Section>
Status read_section(const toml::node& node, const char* name,
                    const std::vector<PlanKey<Section>>& keys, Section& section,
                    const std::string& origin) {
  const toml::table* t = node.as_table();
  if (!t) return bad_input(at(origin, node) + fmt::format("{0} must be a table: [{0}]", name));
  std::set<std::string> known;
  for (const auto& k : keys) known.insert(k.name);
  Status only = only_keys(*t, known, origin, fmt::format("[{}]", name));
  if (!only) return only;
  for (const auto& k : keys)
    if (const toml::node* n = t->get(k.name)) {
      Status read = read_key(*n, k, section, origin);
      if (!read) return read;
    }
  return ok_status();
}

// A string as a TOML basic string: quoted, with its quotes, backslashes and control characters
// escaped, so that any name the reader accepted is written back as the same name.
std::string quoted(std::string_view text) {
  std::ostringstream os;
  os << toml::toml_formatter{toml::value<std::string>(std::string(text)),
                             toml::format_flags::allow_unicode_strings};
  return os.str();
}

// "key = value", then its comment in a column of its own.
std::string commented(const std::string& assignment, std::string_view comment) {
  return fmt::format("{:<28} # {}\n", assignment, comment);
}

template <class Section>
std::string write_section(const std::vector<PlanKey<Section>>& keys, const Section& section) {
  std::string s;
  for (const auto& k : keys) {
    const std::string value =
        std::visit(Overloaded{
                       [&](double Section::*f) { return fmt::format("{}", section.*f); },
                       [&](bool Section::*f) { return fmt::format("{}", section.*f); },
                       [&](Direction Section::*f) { return quoted(to_string(section.*f)); },
                       [&](std::optional<double> Section::*f) {
                         return section.*f ? fmt::format("{}", *(section.*f)) : std::string();
                       },
                       [&](std::vector<ParamBlock> Section::*f) {
                         std::string list;
                         for (const ParamBlock b : section.*f)
                           list += (list.empty() ? "" : ", ") + quoted(to_string(b));
                         return "[" + list + "]";
                       },
                   },
                   k.field);
    if (value.empty()) {  // an optional figure not declared: shown commented out
      s += commented(fmt::format("# {} = 0.0696", k.name),
                     "not declared: the lattice is judged by the noise");
      continue;
    }
    const std::string assignment = fmt::format("{} = {}", k.name, value);
    s += k.comment ? commented(assignment, k.comment) : assignment + "\n";
  }
  return s;
}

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
  auto parsed = parse_toml(text, origin);
  if (!parsed) return parsed.error();
  const toml::table& root = *parsed;
  GYROCAL_TRY(only_keys(root, {"name", "turntable", "fit", "checks", "step"}, origin, "the plan"));
  Plan plan;
  plan.steps.clear();
  auto name = read_string(root, "name", origin);
  if (!name) return name.error();
  plan.name = name->empty() ? "unnamed" : *name;
  if (const toml::node* n = root.get("turntable"))
    GYROCAL_TRY(read_section(*n, "turntable", turntable_keys(), plan.turntable, origin));
  if (const toml::node* n = root.get("fit"))
    GYROCAL_TRY(read_section(*n, "fit", fit_keys(), plan.fit, origin));
  if (const toml::node* n = root.get("checks"))
    GYROCAL_TRY(read_section(*n, "checks", check_keys(), plan.checks, origin));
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
  if (auto builtin = builtin_plan(path_or_default)) return *builtin;
  auto text = read_file(path_or_default);
  if (!text)
    return Error{text.error().code, "plan " + path_or_default + ": " + text.error().message};
  return parse_plan(*text, path_or_default);
}

std::string plan_to_toml(const Plan& plan) {
  std::string s;
  s += "# gyrocal plan: the turntable, the steps to capture and the thresholds that judge them.\n";
  s += "# Format: docs/plan.md. Edit and pass with: gyrocal run --plan FILE\n";
  s += fmt::format("name = {}\n\n", quoted(plan.name));
  s += "[turntable]\n";
  s += write_section(turntable_keys(), plan.turntable);
  s += "\n[fit]\n";
  s += write_section(fit_keys(), plan.fit);
  s += "\n";
  s += commented("[checks]", "live checks of every step: docs/checks.md");
  s += write_section(check_keys(), plan.checks);
  for (const Step& step : plan.steps) {
    s += "\n[[step]]\n";
    s += fmt::format("id = {}\n", quoted(step.id));
    s += commented("principal = " + quoted(step.principal.name()), "axis up");
    s += commented("secondary = " + quoted(step.secondary.name()), "axis the wedge tilts toward");
    s += fmt::format("tilt_deg = {}\n", step.tilt_deg);
    s += fmt::format("duration_s = {}\n", step.duration_s);
    s += commented("role = " + quoted(to_string(step.role)), "calibrate, validate or static");
    if (step.rpm) s += fmt::format("rpm = {}\n", *step.rpm);
  }
  return s;
}

}  // namespace gyrocal
