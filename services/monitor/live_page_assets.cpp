// The live page's HTML, script and style, served by the monitor itself (no CDN, no build step).
// Every number the page shows sits in an element with an id and a data-value attribute holding
// the full-precision value from /api/live, so a test (or a script) reads the page as a user sees
// it and can still compare exactly; the visible text is rounded and carries its unit.
#include "live_page.hpp"

namespace exo::monitor {

const std::string& live_page_html() {
  static const std::string html = R"HTML(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>HUALEX monitor</title>
<link rel="stylesheet" href="/live.css">
</head>
<body>
<header>
  <h1>HUALEX monitor</h1>
  <div class="run">run time <span id="time_s" data-value="">--</span>
    &middot; updated <span id="updates" data-value="0">0</span> times
    &middot; <span id="final" data-value="false">running</span>
    &middot; <span id="connection" class="bad">waiting for the monitor</span></div>
</header>
<section class="cards">
  <div class="card"><h2>Policy</h2>
    <div>version <span id="policy_version_last" data-value="">--</span></div>
    <div>source <span id="policy_source_last" data-value="">--</span></div>
    <div class="why" id="default_gains_reason"></div></div>
  <div class="card"><h2>Controller</h2>
    <div>rate <span id="controller_rate_hz" data-value="">--</span></div>
    <div>deadline misses <span id="deadline_misses" data-value="">--</span>
      (<span id="deadline_miss_percent" data-value="">--</span>)</div>
    <div>jitter <span id="loop_jitter_us" data-value="">--</span></div></div>
  <div class="card"><h2>End-to-end latency</h2>
    <div>median <span id="e2e_median_us" data-value="">--</span>,
      p99 <span id="e2e_p99_us" data-value="">--</span></div>
    <div>last second: median <span id="e2e_interval_median_us" data-value="">--</span></div>
    <div>cycles without command <span id="cycles_without_command_percent" data-value="">--</span></div></div>
  <div class="card"><h2>CAN bus</h2>
    <div>load <span id="bus_load_percent_now" data-value="">--</span>
      (mean <span id="bus_load_percent" data-value="">--</span>)</div>
    <div>frames rejected <span id="can_frames_rejected" data-value="">--</span></div></div>
</section>
<section>
  <h2>Joints <span class="note">(recent window: the last <span id="window_s" data-value="">--</span>)</span></h2>
  <table id="joints">
    <thead><tr><th>joint</th><th>tracking error (recent)</th><th>RMS error (recent)</th>
      <th>interaction torque (recent)</th><th>RMS torque (recent)</th><th>RMS torque (run)</th>
      <th>nMSE (run)</th><th>alpha</th><th>P</th><th>D</th></tr></thead>
    <tbody></tbody>
  </table>
</section>
<section class="two">
  <div><h2>Services</h2><table id="services"><thead><tr><th>service</th><th>state</th>
    <th>last heard</th></tr></thead><tbody></tbody></table></div>
  <div><h2>Faults and rejections</h2><table id="counters"><thead><tr><th>counter</th>
    <th>count</th></tr></thead><tbody></tbody></table></div>
</section>
<script src="/live.js"></script>
</body>
</html>
)HTML";
  return html;
}

const std::string& live_page_style() {
  static const std::string css = R"CSS(body { font-family: sans-serif; margin: 16px; color: #222; background: #fafafa; }
h1 { font-size: 22px; margin: 0 0 4px 0; }
h2 { font-size: 16px; margin: 12px 0 6px 0; }
.note { font-weight: normal; color: #666; font-size: 13px; }
.run { color: #444; font-size: 14px; }
.cards { display: flex; gap: 12px; flex-wrap: wrap; }
.card { background: #fff; border: 1px solid #ddd; border-radius: 6px; padding: 8px 12px; min-width: 210px; font-size: 14px; }
.card h2 { margin-top: 0; }
.why { color: #a55; font-size: 12px; }
table { border-collapse: collapse; background: #fff; font-size: 14px; }
th, td { border: 1px solid #ddd; padding: 3px 8px; text-align: right; }
th:first-child, td:first-child { text-align: left; }
.two { display: flex; gap: 24px; flex-wrap: wrap; }
.ok { color: #1a7f37; font-weight: bold; }
.bad { color: #c62828; font-weight: bold; }
canvas { display: block; }
)CSS";
  return css;
}

const std::string& live_page_script() {
  static const std::string js = R"JS('use strict';
// Polls /api/live twice a second and fills the page; never reloads it.
const PERIOD_MS = 500;
let updates = 0;

// 3 significant digits with a unit: 0.0156 N m, 1000 Hz, 57.3 %.
function fmt(value, unit, digits) {
  if (value === null || value === undefined || !isFinite(value)) return '--';
  let text;
  if (digits !== undefined) text = Number(value).toFixed(digits);
  else if (value === 0) text = '0';
  else {
    const magnitude = Math.abs(value);
    text = magnitude >= 1000 ? Number(value).toFixed(0) : Number(value).toPrecision(3);
    if (text.indexOf('e') >= 0) text = Number(value).toExponential(2);
  }
  return unit ? text + ' ' + unit : text;
}

function show(id, value, unit, digits) {
  const element = document.getElementById(id);
  if (!element) return;
  element.dataset.value = (value === null || value === undefined) ? '' : String(value);
  element.textContent = typeof value === 'string' ? value : fmt(value, unit, digits);
}

function rms(values) {
  let sum = 0, n = 0;
  for (const v of values) if (v !== null && isFinite(v)) { sum += v * v; ++n; }
  return n ? Math.sqrt(sum / n) : null;
}

// A small trace of the recent window, its range printed in its corners (with the unit).
function sparkline(canvas, values, colour, unit) {
  const context = canvas.getContext('2d');
  const w = canvas.width, h = canvas.height;
  context.clearRect(0, 0, w, h);
  const finite = values.filter(v => v !== null && isFinite(v));
  if (finite.length < 2) return;
  let lo = Math.min(...finite), hi = Math.max(...finite);
  if (hi - lo < 1e-12) { hi += 1e-12; lo -= 1e-12; }
  context.strokeStyle = '#bbb';
  const zero = h - 1 - (0 - lo) / (hi - lo) * (h - 2);
  if (zero > 0 && zero < h) { context.beginPath(); context.moveTo(0, zero); context.lineTo(w, zero); context.stroke(); }
  context.strokeStyle = colour;
  context.lineWidth = 1.5;
  context.beginPath();
  let started = false;
  values.forEach((v, i) => {
    if (v === null || !isFinite(v)) { started = false; return; }
    const x = i / (values.length - 1) * (w - 1), y = h - 1 - (v - lo) / (hi - lo) * (h - 2);
    if (started) context.lineTo(x, y); else { context.moveTo(x, y); started = true; }
  });
  context.stroke();
  context.fillStyle = '#555';
  context.font = '10px sans-serif';
  context.fillText('max ' + fmt(hi, unit), 2, 10);
  context.fillText('min ' + fmt(lo, unit), 2, h - 2);
}

function joint_rows(joints) {
  const body = document.querySelector('#joints tbody');
  if (body.children.length === joints.length) return;
  body.innerHTML = '';
  for (const joint of joints) {
    const row = document.createElement('tr');
    row.innerHTML = '<td>' + joint + '</td>' +
      '<td><canvas id="error_plot_' + joint + '" width="260" height="44"></canvas></td>' +
      '<td><span id="recent_rms_error_' + joint + '">--</span></td>' +
      '<td><canvas id="torque_plot_' + joint + '" width="260" height="44"></canvas></td>' +
      '<td><span id="recent_rms_torque_' + joint + '">--</span></td>' +
      '<td><span id="rms_interaction_torque_nm_' + joint + '">--</span></td>' +
      '<td><span id="nmse_' + joint + '">--</span></td>' +
      '<td><span id="alpha_' + joint + '">--</span></td>' +
      '<td><span id="p_' + joint + '">--</span></td>' +
      '<td><span id="d_' + joint + '">--</span></td>';
    body.appendChild(row);
  }
}

function table(selector, rows) {
  const body = document.querySelector(selector + ' tbody');
  body.innerHTML = '';
  for (const cells of rows) {
    const row = document.createElement('tr');
    for (const cell of cells) {
      const td = document.createElement('td');
      if (cell instanceof Node) td.appendChild(cell); else td.textContent = cell;
      row.appendChild(td);
    }
    body.appendChild(row);
  }
}

function value_span(id, value, text, css) {
  const span = document.createElement('span');
  span.id = id;
  span.dataset.value = (value === null || value === undefined) ? '' : String(value);
  span.textContent = text;
  if (css) span.className = css;
  return span;
}

function render(data) {
  const s = data.summary, live = data.live;
  ++updates;
  show('updates', updates, '', 0);
  show('time_s', live.time_s, 's', 1);
  show('final', live.final ? 'run ended: final values (summary.json)' : 'running');
  document.getElementById('final').dataset.value = String(live.final === true);
  show('policy_version_last', s.policy_version_last, '', 0);
  show('policy_source_last', s.policy_source_last === null ? '--' : s.policy_source_last.replace('_', ' '));
  document.getElementById('policy_source_last').dataset.value = s.policy_source_last || '';
  document.getElementById('default_gains_reason').textContent = s.default_gains_reason || '';
  show('controller_rate_hz', s.controller_rate_hz, 'Hz', 1);
  show('deadline_misses', s.deadline_misses, '', 0);
  show('deadline_miss_percent', s.deadline_miss_percent, '%', 3);
  show('loop_jitter_us', s.loop_jitter_us, 'us', 1);
  const e2e = s.e2e_latency_us || {};
  show('e2e_median_us', e2e.median, 'us', 0);
  show('e2e_p99_us', e2e.p99, 'us', 0);
  const interval = live.last_interval || {};
  show('e2e_interval_median_us', interval.e2e_latency_median_us, 'us', 0);
  show('cycles_without_command_percent', s.cycles_without_command_percent, '%', 2);
  show('bus_load_percent_now', interval.bus_load_percent, '%', 1);
  show('bus_load_percent', s.bus_load_percent, '%', 1);
  show('can_frames_rejected', s.can_frames_rejected, '', 0);
  const times = live.recent.time_s;
  show('window_s', times.length > 1 ? times[times.length - 1] - times[0] : null, 's', 1);
  joint_rows(s.joints);
  for (const joint of s.joints) {
    const error = live.recent.tracking_error_rad[joint], torque = live.recent.interaction_torque_nm[joint];
    sparkline(document.getElementById('error_plot_' + joint), error, '#1f77b4', 'rad');
    sparkline(document.getElementById('torque_plot_' + joint), torque, '#d62728', 'N m');
    show('recent_rms_error_' + joint, rms(error), 'rad');
    show('recent_rms_torque_' + joint, rms(torque), 'N m');
    show('rms_interaction_torque_nm_' + joint, s.rms_interaction_torque_nm[joint], 'N m');
    show('nmse_' + joint, s.nmse[joint], '');
    const gains = live.gains[joint] || {};
    show('alpha_' + joint, gains.alpha, '', 3);
    show('p_' + joint, gains.p, 'N m/rad');
    show('d_' + joint, gains.d, 'N m s/rad');
  }
  table('#services', Object.entries(live.services).map(([name, state]) => [
    name,
    value_span('alive_' + name, state.alive, state.alive ? 'live' : (state.age_s === null ? 'not heard' : 'silent'),
               state.alive ? 'ok' : 'bad'),
    value_span('age_' + name, state.age_s, state.age_s === null ? '--' : fmt(state.age_s, 's', 1) + ' ago')]));
  const gateway = s.gateway_commands || {};
  const foreign = s.foreign_writers || {};
  const counters = [
    ['CAN frames rejected', 'can_frames_rejected_count', s.can_frames_rejected],
    ['commands late', 'commands_late', gateway.late],
    ['commands duplicated', 'commands_duplicated', gateway.duplicated],
    ['commands stale', 'commands_stale', gateway.stale],
    ['cycles without command', 'cycles_without_command', gateway.cycles_without_command],
    ['foreign joint commands rejected', 'foreign_joint_command', (foreign.joint_command || {}).rejected],
    ['foreign policy snapshots rejected', 'foreign_policy_snapshot', (foreign.policy_snapshot || {}).rejected],
    ['participants without credentials', 'participants_unauthenticated', s.security.participants_unauthenticated],
    ['participants failing authentication', 'participants_rejected', s.security.participants_rejected],
    ['messages lost (all topics)', 'messages_lost_total', Object.values(s.messages_lost).reduce((a, b) => a + b, 0)],
    ['samples the monitor dropped', 'monitor_dropped_total', Object.values(s.monitor_dropped).reduce((a, b) => a + b, 0)],
    ['SimTruth samples scored', 'sim_truth_samples', s.sim_truth_samples],
    ['joint commands seen', 'joint_commands', s.joint_commands]];
  table('#counters', counters.map(([label, id, value]) => [
    label, value_span(id, value, value === null || value === undefined ? '--' : String(value))]));
}

function poll() {
  fetch('/api/live', {cache: 'no-store'})
    .then(response => { if (!response.ok) throw new Error('HTTP ' + response.status); return response.json(); })
    .then(data => {
      render(data);
      const connection = document.getElementById('connection');
      connection.textContent = 'live';
      connection.className = 'ok';
    })
    .catch(error => {
      const connection = document.getElementById('connection');
      connection.textContent = 'monitor unreachable (' + error.message + ')';
      connection.className = 'bad';
    })
    .finally(() => setTimeout(poll, PERIOD_MS));
}
poll();
)JS";
  return js;
}

}  // namespace exo::monitor
