#include "app/wizard/start_screen.hpp"

#include <cstdlib>

#include "app/procedure/plan_advice.hpp"
#include "app/wizard/terminal.hpp"

namespace gyrocal {

namespace {

constexpr int kEscape = 27;

}  // namespace

StartScreen::StartScreen(const Procedure& procedure) : advice_(advice_for(procedure)) {}

StartScreen::Advice StartScreen::advice_for(const Procedure& procedure) {
  const AdvisorInputs in =
      advisor_inputs_from(procedure.session().data(), procedure.source().channels().mag);
  PredictedAdvice advice = predicted_advice(procedure.plan(), in);
  Advice out{procedure.notes(), advice.completes};
  out.lines.push_back(std::move(advice.summary));
  out.lines.insert(out.lines.end(), advice.warnings.begin(), advice.warnings.end());
  return out;
}

std::optional<ScreenId> StartScreen::tick(WizardState& state, bool /*covered*/) {
  state.watch_placement();
  return std::nullopt;
}

std::optional<ScreenId> StartScreen::key(WizardState& state, int key) {
  if (typing_active_) {
    type_rpm(state, key);
    return std::nullopt;
  }
  if (key == Terminal::kEnter) return state.next_step();
  if (key == 'c' && can_complete(state)) complete_plan(state);
  if (key == 'p' && !other_plan(state).empty()) switch_plan(state);
  if (key == 't') typing_active_ = true;
  if (key == 'q') return ScreenId::kQuit;
  return std::nullopt;
}

WizardView StartScreen::view(WizardState& state) {
  const Procedure& procedure = state.procedure;
  const SessionData& d = procedure.session().data();
  const std::optional<PlacementView>& placement = state.device.placement();
  return StartView{.source_spec = d.source_spec,
                   .rate_hz = procedure.source().nominal_rate_hz(),
                   .rate_seen_hz = placement ? placement->rate_hz : 0.0,
                   .channels = procedure.source().channels(),
                   .plan_name = state.plan().name,
                   .steps = state.plan().steps.size(),
                   .done = procedure.steps_done(),
                   .session_dir = procedure.session().dir(),
                   .resumed = procedure.resumed(),
                   .rpm = state.plan().turntable.rpm,
                   .direction = to_string(state.plan().turntable.direction),
                   .operator_rpm = procedure.operator_rpm(),
                   .typing = typing_,
                   .advice = advice_.lines,
                   .can_complete = can_complete(state),
                   .other_plan = other_plan(state)};
}

bool StartScreen::can_complete(const WizardState& state) const {
  return !state.procedure.source().traits().recorded && advice_.completes;
}

std::string StartScreen::other_plan(const WizardState& state) {
  if (state.procedure.steps_done() > 0 || !state.procedure.session().data().plan_extensions.empty())
    return {};
  if (state.plan().name == "default") return "seed";
  if (state.plan().name == "seed") return "default";
  return {};
}

void StartScreen::switch_plan(WizardState& state) {
  const std::string name = other_plan(state);
  Status replaced = state.procedure.replace_plan(*builtin_plan(name));
  if (!replaced) {
    state.message = "could not switch the plan: " + replaced.error().message;
    return;
  }
  advice_ = advice_for(state.procedure);
  state.message = "plan '" + name + "' for this session";
  advice_.lines.insert(advice_.lines.begin(), state.message);
}

// The advisor's steps are stored with the session: a resume keeps them.
void StartScreen::complete_plan(WizardState& state) {
  if (state.complete_plan() == Completion::kFailed) return;
  advice_ = advice_for(state.procedure);
  advice_.completes = false;  // asked once
  advice_.lines.insert(advice_.lines.begin(), state.message);
}

void StartScreen::type_rpm(WizardState& state, int key) {
  if ((key >= '0' && key <= '9') || key == '.') {
    typing_ += static_cast<char>(key);
  } else if (key == Terminal::kBackspace && !typing_.empty()) {
    typing_.pop_back();
  } else if (key == kEscape) {
    typing_.clear();
    typing_active_ = false;
  } else if (key == Terminal::kEnter) {
    char* end = nullptr;
    const double rpm = std::strtod(typing_.c_str(), &end);
    Status set = end != typing_.c_str() && *end == '\0' ? state.procedure.set_operator_rpm(rpm)
                                                        : bad_input("not a number");
    state.message = set ? "" : "tachometer reading refused: " + set.error().message;
    typing_.clear();
    typing_active_ = false;
  }
}

}  // namespace gyrocal
