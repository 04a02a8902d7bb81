// Source specs: KIND[:ADDRESS][,key=value...], one grammar for every kind.
//   sim                     sim,seed=3,noise=0.02        sim,config=bench.toml,kx=1.01
//   replay:DIR              serial:/dev/ttyUSB0@115200,format=mongoose   hid:16c0:0486
// The address runs from the first ':' to the first ','; keys are unique.
#pragma once

#include <map>
#include <optional>
#include <string>

#include "core/base/result.hpp"

namespace gyrocal {

struct SourceSpec {
  std::string kind;
  std::string address;
  std::map<std::string, std::string> options;

  std::string to_string() const;  // canonical: options in key order
};

Result<SourceSpec> parse_source_spec(const std::string& text);

// A number option, with the spec and key named in the error.
Result<double> spec_number(const SourceSpec& spec, const std::string& key,
                           const std::string& value);

// A live source's stall_s option (SourceTraits::stall_s): its seconds, 0 when not given; not
// positive is an error.
Result<double> spec_stall_s(const SourceSpec& spec);

}  // namespace gyrocal
