// SPDX-License-Identifier: MIT
// The calibration report as one self-contained HTML file: the text and tables
// written here (every piece of outside text escaped), the plots drawn in the
// browser by the plotting library inlined into the file, from the report's JSON
// embedded beside it. Nothing is fetched when the file is opened.
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace tiltctl {

// Where Debian's libjs-chart.js installs Chart.js, minified.
inline constexpr const char *default_chart_js = "/usr/share/javascript/chart.js/chart.min.js";

// Text as HTML character data or a quoted attribute value: & < > " ' escaped,
// control bytes and invalid UTF-8 shown as \xNN (they have no place in HTML).
[[nodiscard]] std::string html_escape(std::string_view text);

// JSON inside <script type="application/json">: '<', '>' and '&' written as
// \u003c, \u003e, \u0026, so no string in it can close the element.
[[nodiscard]] std::string script_safe_json(const nlohmann::json &doc);

// The page. `chart_js` is the library's source; tilt::error when it could close
// its <script> element.
[[nodiscard]] std::string render_report_page(const nlohmann::json &report, const std::string &chart_js);

} // namespace tiltctl
