// SPDX-License-Identifier: MIT
// The report's HTML: tables written here from the report's JSON, plots drawn by
// Chart.js in the browser from the same JSON. Text from files (serials, paths)
// goes through html_escape; the JSON through script_safe_json; the scripts draw
// labels on canvases and never build markup from data.
#include "report_page.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <initializer_list>

#include "tilt/error.hpp"
#include "tilt/utf8.hpp"

namespace tiltctl {

namespace {

using nlohmann::json;

constexpr const char *page_style = R"css(
body { font-family: "DejaVu Sans", sans-serif; margin: 0 auto; max-width: 1100px; padding: 16px 24px;
       color: #111; background: #fff; }
h1 { font-size: 24px; margin: 8px 0; }
h2 { font-size: 18px; margin: 24px 0 8px; border-bottom: 1px solid #bbb; }
table { border-collapse: collapse; margin: 8px 0; font-size: 13px; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: left; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
.plots { display: flex; flex-wrap: wrap; gap: 12px; }
.plot { position: relative; height: 300px; flex: 1 1 340px; }
.plot.wide { flex-basis: 100%; }
.note { color: #555; font-size: 13px; }
)css";

// The plots' colours (var colour) are what tests/report/ looks for in the
// screenshot: change both together.
constexpr const char *page_script = R"js(
(function () {
  'use strict';
  var data = JSON.parse(document.getElementById('report-data').textContent);
  var colour = { x: '#1f77b4', y: '#d62728', z: '#2ca02c', pitch: '#9467bd', roll: '#ff7f0e',
                 claim: '#000000', claimMax: '#7f7f7f' };
  Chart.defaults.animation = false;
  Chart.defaults.responsive = true;
  Chart.defaults.maintainAspectRatio = false;
  Chart.defaults.font.family = '"DejaVu Sans", sans-serif';
  Chart.defaults.color = '#222';
  function xy(pairs) { return pairs.map(function (p) { return { x: p[0], y: p[1] }; }); }
  function axisTitle(text) { return { display: true, text: text }; }
  var charts = {};
  function draw(id, config) {
    var canvas = document.getElementById(id);
    if (canvas) charts[id] = new Chart(canvas, config);
  }
  function curve(label, pairs, c, dashed) {
    return { label: label, data: xy(pairs), showLine: true, borderColor: c, backgroundColor: c,
             borderWidth: 3, pointRadius: 0, borderDash: dashed ? [6, 4] : [] };
  }
  function points(label, pairs, c) {
    return { label: label, data: xy(pairs), borderColor: '#000000', backgroundColor: c,
             pointRadius: 6, pointBorderWidth: 1, showLine: false };
  }
  function tempScale() { return { type: 'linear', min: -40, max: 105, title: axisTitle('temperature (°C)') }; }
  data.axes.forEach(function (ax) {
    draw('plot-offset-' + ax.name, { type: 'scatter', data: { datasets: [
        curve(ax.name + ': fitted offset(T)', ax.offset_curve, colour[ax.name]),
        points(ax.name + ': flip pairs', ax.offset_points, colour[ax.name])] },
      options: { plugins: { title: { display: true, text: 'offset of ' + ax.name + ' over temperature' } },
                 scales: { x: tempScale(), y: { title: axisTitle('offset (mg)') } } } });
  });
  var gainSets = [];
  data.axes.forEach(function (ax) {
    gainSets.push(curve(ax.name + ': fitted gain(T)', ax.gain_curve, colour[ax.name]));
    gainSets.push(points(ax.name + ': flip pairs', ax.gain_points, colour[ax.name]));
  });
  draw('plot-gain', { type: 'scatter', data: { datasets: gainSets },
    options: { plugins: { title: { display: true, text: 'gain error over temperature' } },
               scales: { x: tempScale(), y: { title: axisTitle('gain − 1 (%)') } } } });
  var linSets = [];
  data.axes.forEach(function (ax) {
    linSets.push(curve(ax.name + ': removed k2·a² + k3·a³', ax.linearity_curve, colour[ax.name], true));
    linSets.push(points(ax.name + ': left by the calibration', ax.residual_points, colour[ax.name]));
  });
  draw('plot-linearity', { type: 'scatter', data: { datasets: linSets },
    options: { plugins: { title: { display: true, text: 'linearity: residual per capture, and the fitted term removed' } },
               scales: { x: { type: 'linear', min: -1, max: 1, title: axisTitle('expected reading (g)') },
                         y: { title: axisTitle('residual (mg)') } } } });
  var terms = ['sensitivity', 'initial_offset', 'nonlinearity', 'cross_axis', 'temperature_drift',
               'other_offset', 'fit_residual', 'noise'];
  draw('plot-budget', { type: 'bar', data: {
      labels: terms.map(function (t) { return t.replace('_', ' '); }),
      datasets: data.budget.accuracy.terms.map(function (t) {
        return { label: t.axis, backgroundColor: colour[t.axis], borderWidth: 0,
                 data: terms.map(function (k) { return t[k + '_mg']; }) };
      }) },
    options: { plugins: { title: { display: true, text: 'standard uncertainty per term (mg), reading at level' } },
               scales: { y: { beginAtZero: true, title: axisTitle('mg') } } } });
  var e = data.errors;
  if (e) {
    var top = Math.max.apply(null, e.pitch_counts.concat(e.roll_counts)) * 1.1;
    function bars(label, counts, c) {
      return { type: 'bar', label: label, backgroundColor: c, borderWidth: 0,
               barPercentage: 1.0, categoryPercentage: 0.9,
               data: e.bin_centres_deg.map(function (x, i) { return { x: x, y: counts[i] }; }) };
    }
    function vline(label, at, c, dashed) {
      return { type: 'line', label: label, borderColor: c, backgroundColor: c, borderWidth: 3,
               pointRadius: 0, borderDash: dashed ? [6, 4] : [], data: [{ x: at, y: 0 }, { x: at, y: top }] };
    }
    draw('plot-errors', { type: 'bar', data: { datasets: [
        bars('pitch error', e.pitch_counts, colour.pitch), bars('roll error', e.roll_counts, colour.roll),
        vline('claimed Accuracy, median (±)', e.accuracy_median_deg, colour.claim),
        vline('', -e.accuracy_median_deg, colour.claim),
        vline('claimed Accuracy, largest (±)', e.accuracy_max_deg, colour.claimMax, true),
        vline('', -e.accuracy_max_deg, colour.claimMax, true)] },
      options: { plugins: { title: { display: true, text: 'error of the replayed readings beside the Accuracy claimed' },
                            legend: { labels: { filter: function (item) { return item.text !== ''; } } } },
                 scales: { x: { type: 'linear', offset: false, title: axisTitle('reading − true angle (°)') },
                           y: { beginAtZero: true, max: top, title: axisTitle('readings') } } } });
  }
  // Where each plot's data area landed on the page (left, top, width, height; the
  // title, legend and axes excluded), for the screenshot test: a serialized DOM
  // carries it.
  var rects = {};
  Object.keys(charts).forEach(function (id) {
    var r = charts[id].canvas.getBoundingClientRect(), a = charts[id].chartArea;
    rects[id] = [r.left + window.scrollX + a.left, r.top + window.scrollY + a.top,
                 a.right - a.left, a.bottom - a.top];
  });
  document.body.setAttribute('data-layout', JSON.stringify(rects));
  document.body.setAttribute('data-height', String(document.documentElement.scrollHeight));
})();
)js";

std::string number(double v, int decimals)
{
	if (!std::isfinite(v))
		return "—";
	char buf[64];
	std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
	return buf;
}

std::string text_of(const json &v)
{
	return v.is_string() ? v.get<std::string>() : v.dump();
}

void row(std::string &out, std::initializer_list<std::string> cells, bool header = false)
{
	out += "<tr>";
	for (const auto &c : cells)
		out += header ? "<th>" + c + "</th>" : "<td>" + c + "</td>";
	out += "</tr>\n";
}

// Cells given already escaped: numbers from number(), text through html_escape.
void numeric_row(std::string &out, const std::string &label, std::initializer_list<std::string> cells)
{
	out += "<tr><th>" + label + "</th>";
	for (const auto &c : cells)
		out += "<td class=\"n\">" + c + "</td>";
	out += "</tr>\n";
}

void part_section(const json &r, std::string &out)
{
	const json &p = r["part"];
	const std::string serial = p["serial"].get<std::string>();
	out += "<h2 id=\"part\">Part</h2>\n<table>\n";
	row(out, {"Model", html_escape(p["model"].get<std::string>().empty() ? "unknown" : p["model"].get<std::string>())});
	row(out, {"Serial", serial.empty() ? "none (not identified)" : "<span id=\"serial\">" + html_escape(serial) + "</span>"});
	row(out, {"Accelerometer axes", std::to_string(p["accel_axes"].get<unsigned>())});
	row(out, {"Steps", html_escape(p["steps"].get<std::string>())});
	row(out, {"Created", html_escape(p["created"].get<std::string>())});
	std::string points;
	for (const auto &t : p["temperature_points_c"])
		points += (points.empty() ? "" : ", ") + number(t.get<double>(), 2);
	row(out, {"Temperature points", points.empty() ? "not measured (no temp_c)" : points + " °C"});
	row(out, {"Reference temperature", number(p["reference_temperature_c"].get<double>(), 2) + " °C"});
	row(out, {"Fit residual", number(p["residual_rms_mg"].get<double>(), 3) + " mg rms"});
	row(out, {"Calibration file", html_escape(p["file"].get<std::string>())});
	out += "</table>\n";
}

void method_section(const json &r, std::string &out)
{
	out += "<h2 id=\"method\">Method</h2>\n<ol>\n";
	for (const auto &s : r["method"])
		out += "<li><b>" + html_escape(s["step"].get<std::string>()) + "</b>: " +
		       html_escape(s["text"].get<std::string>()) + "</li>\n";
	out += "</ol>\n";
	if (!r["captures"].empty()) {
		out += "<table>\n";
		row(out, {"Capture", "Kind", "Position / true angles", "Temperature", "Samples / readings"}, true);
		for (const auto &c : r["captures"]) {
			const bool cal = c["kind"] == "calibration";
			row(out, {html_escape(c["file"].get<std::string>()), html_escape(c["kind"].get<std::string>()),
				  cal ? html_escape(c["position"].get<std::string>())
				      : "pitch " + number(c["pitch_deg"].get<double>(), 3) + "°, roll " +
						number(c["roll_deg"].get<double>(), 3) + "°",
				  cal ? (c["temperature_c"].is_null() ? "—" : number(c["temperature_c"].get<double>(), 2) + " °C") : "",
				  std::to_string(cal ? c["samples"].get<std::size_t>() : c["readings"].get<std::size_t>())});
		}
		out += "</table>\n";
	}
}

void coefficient_section(const json &r, std::string &out)
{
	out += "<h2 id=\"offset\">Offset over temperature</h2>\n<div class=\"plots\">\n";
	for (const auto &ax : r["axes"])
		out += "<div class=\"plot\"><canvas id=\"plot-offset-" + ax["name"].get<std::string>() + "\"></canvas></div>\n";
	out += "</div>\n<h2 id=\"gain\">Gain</h2>\n<table>\n";
	row(out, {"axis", "offset at ref. (mg)", "offset b (mg/°C)", "offset a (mg/°C²)", "gain at ref.",
		  "gain b (ppm/°C)", "gain a (ppm/°C²)", "k2", "k3"},
	    true);
	for (const auto &ax : r["axes"]) {
		const json &o = ax["offset_g"], &g = ax["gain"];
		numeric_row(out, ax["name"].get<std::string>(),
			    {number(1e3 * o["c"].get<double>(), 3), number(1e3 * o["b"].get<double>(), 5),
			     number(1e3 * o["a"].get<double>(), 7), number(g["c"].get<double>(), 6),
			     number(1e6 * g["b"].get<double>(), 3), number(1e6 * g["a"].get<double>(), 5),
			     number(ax["k2"].get<double>(), 6), number(ax["k3"].get<double>(), 6)});
	}
	out += "</table>\n";
	if (r["part"].contains("cross_axis")) {
		out += "<p>Cross-axis matrix (six-position):</p>\n<table>\n";
		for (const auto &line : r["part"]["cross_axis"]) {
			out += "<tr>";
			for (const auto &v : line)
				out += "<td class=\"n\">" + number(v.get<double>(), 6) + "</td>";
			out += "</tr>\n";
		}
		out += "</table>\n";
	}
	out += "<div class=\"plots\"><div class=\"plot wide\"><canvas id=\"plot-gain\"></canvas></div></div>\n";
	out += "<h2 id=\"linearity\">Linearity residuals</h2>\n";
	bool any_residual = false;
	for (const auto &ax : r["axes"])
		any_residual = any_residual || !ax["residual_points"].empty() || ax["k2"] != 0.0 || ax["k3"] != 0.0;
	if (any_residual)
		out += "<div class=\"plots\"><div class=\"plot wide\"><canvas id=\"plot-linearity\"></canvas></div></div>\n";
	else
		out += "<p class=\"note\">The calibration holds no linearity term and no calibration capture "
		       "was given: nothing to show.</p>\n";
}

void budget_section(const json &r, std::string &out)
{
	const json &b = r["budget"];
	out += "<h2 id=\"budget\">Error budget</h2>\n<p>The article's worst-case Table 1 "
	       "(tiltctl budget):</p>\n<table>\n";
	row(out, {"", "Sensitivity", "Initial offset", "Nonlinearity", "Offset variation", "Noise", "Total", "Worst case"}, true);
	for (const auto &c : b["table1"])
		numeric_row(out, html_escape(c["name"].get<std::string>()),
			    {number(c["sensitivity_mg"].get<double>(), 1) + " mg",
			     number(c["initial_offset_mg"].get<double>(), 1) + " mg",
			     number(c["nonlinearity_mg"].get<double>(), 1) + " mg",
			     number(c["offset_variation_mg"].get<double>(), 1) + " mg",
			     number(c["noise_mg"].get<double>(), 1) + " mg", number(c["total_mg"].get<double>(), 1) + " mg",
			     number(c["worst_case_deg"].get<double>(), 2) + "°"});
	out += "</table>\n";
	const json &a = b["accuracy"];
	out += "<p>This calibration's 99 % bound (libtilt accuracy, as tiltd's Accuracy) for a reading "
	       "at level, " +
	       (a["temperature_c"].is_null() ? std::string("temperature unknown")
					      : number(a["temperature_c"].get<double>(), 1) + " °C") +
	       ", " + std::to_string(a["averaged"].get<std::size_t>()) + " samples averaged, " +
	       number(a["noise_rms_mg"].get<double>(), 1) + " mg rms noise" +
	       (a["part_identified"].get<bool>() ? "" : ", part not identified (no credit for the calibration)") +
	       ": pitch ±<b>" + number(a["pitch_deg"].get<double>(), 3) + "°</b>, roll ±<b>" +
	       number(a["roll_deg"].get<double>(), 3) + "°</b>: the " +
	       number(100.0 * a["coverage"].get<double>(), 0) +
	       " % quantile of the terms below, each a uniform or Gaussian error, " +
	       number(a["coverage_factor"].get<double>(), 2) +
	       " times their combined standard uncertainty (a Gaussian's would be 2.58).</p>\n<table>\n";
	row(out, {"axis", "sensitivity", "initial offset", "nonlinearity", "cross-axis", "temperature drift",
		  "other offset", "fit residual", "noise", "combined (mg)"},
	    true);
	for (const auto &t : a["terms"])
		numeric_row(out, t["axis"].get<std::string>(),
			    {number(t["sensitivity_mg"].get<double>(), 3), number(t["initial_offset_mg"].get<double>(), 3),
			     number(t["nonlinearity_mg"].get<double>(), 3), number(t["cross_axis_mg"].get<double>(), 3),
			     number(t["temperature_drift_mg"].get<double>(), 3),
			     number(t["other_offset_mg"].get<double>(), 3), number(t["fit_residual_mg"].get<double>(), 3),
			     number(t["noise_mg"].get<double>(), 3), number(t["combined_mg"].get<double>(), 3)});
	out += "</table>\n<div class=\"plots\"><div class=\"plot wide\"><canvas id=\"plot-budget\"></canvas></div></div>\n";
}

void errors_section(const json &r, std::string &out)
{
	out += "<h2 id=\"errors\">Errors against the Accuracy claimed</h2>\n";
	const json &e = r["errors"];
	if (e.is_null()) {
		out += "<p class=\"note\">No capture of known angles was given (simulate --pitch/--roll writes "
		       "them): no errors to show.</p>\n";
		return;
	}
	out += "<p>" + std::to_string(e["readings"].get<std::size_t>()) + " stationary readings of " +
	       std::to_string(e["captures"].size()) + " replayed captures. Accuracy claimed: median ±" +
	       number(e["accuracy_median_deg"].get<double>(), 3) + "°, from ±" +
	       number(e["accuracy_min_deg"].get<double>(), 3) + "° to ±" +
	       number(e["accuracy_max_deg"].get<double>(), 3) + "°. |error|: median " +
	       number(e["error_median_abs_deg"].get<double>(), 3) + "°, 99th percentile " +
	       number(e["error_p99_abs_deg"].get<double>(), 3) + "°, largest " +
	       number(e["error_max_abs_deg"].get<double>(), 3) + "°. Within the Accuracy claimed: pitch " +
	       number(100.0 * e["pitch_within_accuracy"].get<double>(), 1) + " %, roll " +
	       number(100.0 * e["roll_within_accuracy"].get<double>(), 1) + " % (the bound is 99 %).</p>\n";
	out += "<div class=\"plots\"><div class=\"plot wide\"><canvas id=\"plot-errors\"></canvas></div></div>\n";
}

} // namespace

std::string html_escape(std::string_view text)
{
	std::string out;
	out.reserve(text.size());
	for (std::size_t i = 0; i < text.size();) {
		const auto c = static_cast<unsigned char>(text[i]);
		auto hex = [&out](unsigned char b) {
			char buf[8];
			std::snprintf(buf, sizeof buf, "\\x%02x", b);
			out += buf;
		};
		if (c >= 0x80) {
			const std::size_t len = c >= 0xf0 ? 4 : c >= 0xe0 ? 3 : c >= 0xc0 ? 2 : 1;
			const auto seq = text.substr(i, len);
			if (seq.size() == len && len > 1 && !tilt::first_invalid_utf8(seq)) {
				out += seq;
				i += len;
			} else {
				hex(c);
				++i;
			}
			continue;
		}
		switch (c) {
		case '&': out += "&amp;"; break;
		case '<': out += "&lt;"; break;
		case '>': out += "&gt;"; break;
		case '"': out += "&quot;"; break;
		case '\'': out += "&#39;"; break;
		default:
			if (c < 0x20 || c == 0x7f)
				hex(c);
			else
				out += static_cast<char>(c);
		}
		++i;
	}
	return out;
}

std::string script_safe_json(const nlohmann::json &doc)
{
	// Invalid UTF-8 becomes U+FFFD rather than an exception: text from a file.
	const std::string text = doc.dump(-1, ' ', false, json::error_handler_t::replace);
	std::string out;
	out.reserve(text.size());
	for (const char c : text) {
		switch (c) {
		case '<': out += "\\u003c"; break;
		case '>': out += "\\u003e"; break;
		case '&': out += "\\u0026"; break;
		default: out += c;
		}
	}
	return out;
}

std::string render_report_page(const nlohmann::json &report, const std::string &chart_js)
{
	// The library is inlined as it is; text that would end its element is refused.
	for (std::size_t at = chart_js.find("</"); at != std::string::npos; at = chart_js.find("</", at + 2)) {
		std::string tag = chart_js.substr(at + 2, 6);
		for (auto &ch : tag)
			ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
		if (tag == "script")
			throw tilt::error("the plotting library contains '</script' and cannot be inlined");
	}
	const json &p = report["part"];
	std::string title = "Calibration report: " + text_of(p["model"]);
	if (!p["serial"].get<std::string>().empty())
		title += " " + p["serial"].get<std::string>();
	std::string out = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
			  "<meta name=\"generator\" content=\"tiltctl report\">\n<title>" +
			  html_escape(title) + "</title>\n<style>" + page_style + "</style>\n</head>\n<body>\n<h1>" +
			  html_escape(title) + "</h1>\n";
	part_section(report, out);
	method_section(report, out);
	coefficient_section(report, out);
	budget_section(report, out);
	errors_section(report, out);
	out += "<script id=\"report-data\" type=\"application/json\">" + script_safe_json(report) +
	       "</script>\n<script>\n" + chart_js + "\n</script>\n<script>" + page_script +
	       "</script>\n</body>\n</html>\n";
	return out;
}

} // namespace tiltctl
