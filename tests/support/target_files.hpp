// Readers of the other tools' calibration files, written from each tool's own loader
// (docs/export.md cites them), and their corrections applied as each tool applies them: what
// the exporters' tests hold gyrocal's files to, independently of the exporters' code.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace gyrocal::testing {

// QGroundControl's parameter file (ParameterManager's loader): '#' lines skipped, every other
// line exactly five tab-separated fields: vehicle id, component id, name, value, MAV_PARAM_TYPE.
struct QgcParam {
  int vehicle = 0, component = 0, type = 0;
  std::string value;
};
inline std::map<std::string, QgcParam> read_qgc_params(const std::string& text) {
  std::map<std::string, QgcParam> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    size_t at = 0;
    for (size_t tab; (tab = line.find('\t', at)) != std::string::npos; at = tab + 1)
      f.push_back(line.substr(at, tab - at));
    f.push_back(line.substr(at));
    if (f.size() != 5) throw std::runtime_error("not five tab-separated fields: " + line);
    out[f[2]] = {std::stoi(f[0]), std::stoi(f[1]), std::stoi(f[4]), f[3]};
  }
  return out;
}

// pymavlink's and MAVProxy's `param load` (mavparm.load): '#' lines skipped, commas read as
// spaces, exactly two whitespace-separated tokens a line.
inline std::map<std::string, double> read_parm(const std::string& text) {
  std::map<std::string, double> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    for (char& c : line)
      if (c == ',') c = ' ';
    std::istringstream fields(line);
    std::string name, value, extra;
    fields >> name >> value;
    if (name.empty()) continue;
    if (value.empty() || (fields >> extra)) throw std::runtime_error("not NAME VALUE: " + line);
    out[name] = std::stod(value);
  }
  return out;
}

// The 3×3 (or 4×4) matrix under `key:` in an OpenCV-style YAML of rows `- [a, b, c]`, as
// OpenVINS's parser reads it (row r, column c: element (r, c)).
inline Eigen::MatrixXd yaml_matrix(const std::string& text, const std::string& key, int n = 3) {
  const size_t at = text.find("\n  " + key + ":\n");
  if (at == std::string::npos) throw std::runtime_error("no " + key);
  std::istringstream in(text.substr(at + key.size() + 5));
  Eigen::MatrixXd m(n, n);
  std::string line;
  for (int r = 0; r < n; ++r) {
    std::getline(in, line);
    const size_t open = line.find('['), close = line.find(']');
    if (line.find("- [") == std::string::npos || close == std::string::npos)
      throw std::runtime_error(key + ": not a row: " + line);
    std::string row = line.substr(open + 1, close - open - 1);
    for (char& c : row)
      if (c == ',') c = ' ';
    std::istringstream values(row);
    for (int c = 0; c < n; ++c)
      if (!(values >> m(r, c))) throw std::runtime_error(key + ": short row: " + line);
  }
  return m;
}
inline double yaml_number(const std::string& text, const std::string& key) {
  const size_t at = text.find("\n  " + key + ":");
  if (at == std::string::npos) throw std::runtime_error("no " + key);
  return std::stod(text.substr(at + key.size() + 4));
}

}  // namespace gyrocal::testing
