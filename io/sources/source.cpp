#include "io/sources/source.hpp"

#include "io/sources/replay_source.hpp"
#include "io/sources/sim_source.hpp"
#include "io/sources/source_spec.hpp"

namespace gyrocal {

Result<std::unique_ptr<Source>> open_source(const std::string& text) {
  auto spec = parse_source_spec(text);
  if (!spec) return spec.error();
  if (spec->kind == "sim") {
    auto config = sim_config_from_spec(*spec);
    if (!config) return config.error();
    // Real-time pacing changes when samples arrive, not what they are: it is not part of the
    // source's identity, so a session captured in real time resumes at full speed and back.
    SourceSpec identity = *spec;
    identity.options.erase("realtime");
    identity.options.erase("speed");
    return std::unique_ptr<Source>(std::make_unique<SimSource>(*config, identity.to_string()));
  }
  if (spec->kind == "replay") return ReplaySource::open(*spec);
  return bad_input("source '" + text + "': unknown kind '" + spec->kind +
                   "'; this build has: sim[,key=value...], replay:DIR");
}

}  // namespace gyrocal
