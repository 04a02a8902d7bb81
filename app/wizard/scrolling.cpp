#include "app/wizard/scrolling.hpp"

#include <algorithm>

namespace gyrocal {

Drawing scrolled(const Drawing& screen, int& scroll, int width, int height, bool utf8) {
  const std::vector<std::string>& lines = screen.lines;
  const auto fixed = static_cast<int>(std::min(screen.fixed_rows, lines.size()));
  const int visible = std::max(1, height - fixed);
  const int body = static_cast<int>(lines.size()) - fixed;
  if (body <= visible) {
    scroll = 0;
    return screen;
  }
  scroll = std::clamp(scroll, 0, body - visible);
  Drawing window;
  window.fixed_rows = screen.fixed_rows;
  window.lines.assign(lines.begin() + scroll, lines.begin() + scroll + visible);
  window.lines.insert(window.lines.end(), lines.end() - fixed, lines.end());
  // The longest hint that fits on a fixed row, the key line first.
  const std::vector<std::string> hints = {utf8 ? "    ↑↓ PgUp PgDn: more" : "    PgUp PgDn: more",
                                          utf8 ? "  ↓ more" : "  PgDn: more"};
  bool hinted = false;
  for (const std::string& hint : hints)
    for (auto row = window.lines.rbegin(); !hinted && row != window.lines.rbegin() + fixed; ++row)
      if (display_columns(*row) + display_columns(hint) <= static_cast<size_t>(width)) {
        *row += hint;
        hinted = true;
      }
  for (ToneMark m : screen.marks) {
    const auto row = static_cast<int>(m.row);
    if (row >= body) {
      m.row = static_cast<size_t>(visible + row - body);
    } else if (row >= scroll && row < scroll + visible) {
      m.row = static_cast<size_t>(row - scroll);
    } else {
      continue;
    }
    window.marks.push_back(m);
  }
  return window;
}

}  // namespace gyrocal
