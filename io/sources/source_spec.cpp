#include "io/sources/source_spec.hpp"

#include <charconv>
#include <cmath>

namespace gyrocal {

std::string SourceSpec::to_string() const {
  std::string s = kind;
  if (!address.empty()) s += ":" + address;
  for (const auto& [k, v] : options) s += "," + k + "=" + v;
  return s;
}

Result<SourceSpec> parse_source_spec(const std::string& text) {
  SourceSpec spec;
  const size_t comma = text.find(',');
  const std::string head = text.substr(0, comma);
  const size_t colon = head.find(':');
  spec.kind = head.substr(0, colon);
  if (colon != std::string::npos) spec.address = head.substr(colon + 1);
  if (spec.kind.empty())
    return bad_input("source '" + text +
                     "': no kind; write KIND[:ADDRESS][,key=value...], e.g. sim or replay:DIR");
  if (colon != std::string::npos && spec.address.empty())
    return bad_input("source '" + text + "': empty address after ':'");
  size_t pos = comma;
  while (pos != std::string::npos) {
    const size_t next = text.find(',', pos + 1);
    const std::string item =
        text.substr(pos + 1, next == std::string::npos ? std::string::npos : next - pos - 1);
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      return bad_input("source '" + text + "': option '" + item + "' is not key=value");
    const std::string key = item.substr(0, eq);
    if (!spec.options.emplace(key, item.substr(eq + 1)).second)
      return bad_input("source '" + text + "': option '" + key + "' is given twice");
    pos = next;
  }
  return spec;
}

Result<double> spec_number(const SourceSpec& spec, const std::string& key,
                           const std::string& value) {
  double x = 0;
  const char* end = value.data() + value.size();
  const auto [ptr, ec] = std::from_chars(value.data(), end, x);
  if (ec != std::errc() || ptr != end || !std::isfinite(x))
    return bad_input("source '" + spec.to_string() + "': option " + key + "='" + value +
                     "' is not a number");
  return x;
}

Result<double> spec_stall_s(const SourceSpec& spec) {
  const auto it = spec.options.find("stall_s");
  if (it == spec.options.end()) return 0.0;
  auto x = spec_number(spec, "stall_s", it->second);
  if (!x) return x.error();
  if (*x <= 0)
    return bad_input("source '" + spec.to_string() +
                     "': stall_s must be positive (seconds of silence)");
  return *x;
}

}  // namespace gyrocal
