// Plans as TOML files (docs/plan.md). Unknown keys are errors, so a typo never silently
// falls back to a default; every error names the file and line.
#pragma once

#include <string>
#include <string_view>

#include "core/base/result.hpp"
#include "core/model/plan.hpp"

namespace gyrocal {

// `origin` names the text in errors (a path, or "<session>").
Result<Plan> parse_plan(std::string_view toml_text, const std::string& origin);
// "default" and "seed" are the built-in plans (core/model/plan.hpp); anything else is a path.
Result<Plan> load_plan(const std::string& path_or_default);
// A complete, commented TOML file that parse_plan reads back to the same plan.
std::string plan_to_toml(const Plan& plan);

}  // namespace gyrocal
