// bondlift explorer: controls -> POST /api/simulate -> plots, numbers, warnings, mechanism.
// Every value is sent as text with its unit ("4.3 m") and checked by the server exactly as
// a lift file's value is; the page never computes physics, it only draws the answers.
"use strict";

const MAX_POINTS = 800;           // rows of the series drawn (each column's extremes kept)
const DRAG_POINTS = 300;          // ... while a slider is dragged
const state = {
  controls: [], overrides: {}, inFlight: false, pending: false, last: null, frame: 0,
  playing: false, stats: {requests: 0, drawn: 0, lastMs: null, serverMs: null, errors: 0,
    afresh: 0, linesOnly: 0, ranged: 0},  // plots drawn afresh, lines only, axes ranged
};
window.explorer = state;          // for scripts and the browser tests

const $ = (id) => document.getElementById(id);
const fmt = (v, digits = 3) => (v === null || v === undefined || !isFinite(v)) ? "n/a" :
  (Math.abs(v) >= 1e5 || (Math.abs(v) < 1e-3 && v !== 0)) ? v.toExponential(digits - 1) :
  Number(v.toPrecision(digits)).toString();

// ------------------------------------------------------------------ controls
function sliderToValue(c, position) {
  const t = position / 1000;
  if (c.log) return Math.exp(Math.log(c.min) + t * (Math.log(c.max) - Math.log(c.min)));
  return c.min + t * (c.max - c.min);
}
function valueToSlider(c, value) {
  if (value === null || value === undefined) return 0;
  const t = c.log ? (Math.log(value) - Math.log(c.min)) / (Math.log(c.max) - Math.log(c.min))
    : (value - c.min) / (c.max - c.min);
  return Math.round(1000 * Math.min(1, Math.max(0, t)));
}
function quantityText(value, unit) {
  const number = Number(value.toPrecision(4)).toString();
  return unit ? `${number} ${unit}` : number;
}
function label(key) {
  const words = key.replace(/^scenario\./, "").replace(/^drive\.motor\./, "motor ")
    .replace(/^drive\./, "").replace(/_/g, " ").replace(/\./g, " ");
  return words.charAt(0).toUpperCase() + words.slice(1);
}

function buildControls(list) {
  const aside = $("controls");
  aside.innerHTML = "";
  const groups = {};
  const open = new Set(["Mechanism", "Motor", "Drive", "Controller", "Scenario", "Actuator placement"]);
  for (const c of list) {
    if (!groups[c.group]) {
      const details = document.createElement("details");
      details.open = open.has(c.group);
      details.innerHTML = `<summary>${c.group}</summary>`;
      aside.appendChild(details);
      groups[c.group] = details;
    }
    groups[c.group].appendChild(controlElement(c));
  }
}

function controlElement(c) {
  const row = document.createElement("div");
  row.className = "control";
  row.dataset.key = c.key;
  row.title = c.doc || "";
  const unit = c.unit ? ` (${c.unit})` : "";
  row.innerHTML = `<label><span>${label(c.key)}<span class="unit">${unit}</span></span>` +
    `<span class="key">${c.key}</span></label>`;
  if (c.kind === "choice" || c.kind === "integer") {
    const select = document.createElement("select");
    select.name = c.key;
    if (c.value === null || c.value === undefined) {
      const option = document.createElement("option");
      option.value = ""; option.textContent = "(default)";
      select.appendChild(option);
    }
    for (const choice of c.choices) {
      const option = document.createElement("option");
      option.value = option.textContent = choice;
      select.appendChild(option);
    }
    select.value = c.value === null || c.value === undefined ? "" : String(c.value);
    select.addEventListener("change", () => {
      if (select.value === "") { delete state.overrides[c.key]; schedule(); return; }
      setOverride(c, select.value);
    });
    row.appendChild(select);
    return row;
  }
  const slider = document.createElement("input");
  slider.type = "range"; slider.min = 0; slider.max = 1000; slider.name = c.key;
  slider.value = valueToSlider(c, c.value);
  slider.disabled = c.value === null;
  const text = document.createElement("input");
  text.type = "text"; text.name = c.key; text.spellcheck = false;
  text.value = c.value === null ? "" : quantityText(c.value, c.unit);
  text.placeholder = c.value === null ? `none (e.g. ${c.example})` : "";
  slider.addEventListener("input", () => {   // dragging: quick runs, no pin-force envelopes
    const value = sliderToValue(c, Number(slider.value));
    text.value = quantityText(value, c.unit);
    setOverride(c, text.value, false);
  });
  slider.addEventListener("change", () => schedule(true));  // released: the complete run
  text.addEventListener("change", () => {
    let given = text.value.trim();
    if (given === "") { delete state.overrides[c.key]; row.classList.remove("changed"); schedule(); return; }
    if (/^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$/.test(given) && c.unit) given = `${given} ${c.unit}`;
    text.value = given;
    const number = parseFloat(given);
    if (isFinite(number)) { slider.disabled = false; slider.value = valueToSlider(c, number); }
    setOverride(c, given);
  });
  row.appendChild(slider);
  row.appendChild(text);
  return row;
}

function setOverride(c, value, complete = true) {
  state.overrides[c.key] = value;
  const row = document.querySelector(`.control[data-key="${c.key}"]`);
  if (row) row.classList.add("changed");
  schedule(complete);
}

// ------------------------------------------------------------------ requests
function schedule(complete = true) {
  // while a run is in flight only the latest design waits: dragging never queues runs;
  // a complete run (with the summary's pin-force envelopes) asked for meanwhile wins
  state.complete = state.pending ? state.complete || complete : complete;
  if (state.inFlight) { state.pending = true; return; }
  simulate();
}

async function simulate() {
  const complete = state.complete !== false;
  state.inFlight = true; state.pending = false;
  const started = performance.now();
  setStatus("busy", "simulating...");
  const slow = setTimeout(() => setStatus("busy", "still working: a design of a new structure " +
    "(stages, formulation, reference, controller actions) is compiled once, then kept"), 2000);
  state.stats.requests += 1;
  let response, body;
  try {
    response = await fetch("/api/simulate", {
      method: "POST", headers: {"Content-Type": "application/json"},
      body: JSON.stringify({overrides: state.overrides, max_points: complete ? MAX_POINTS : DRAG_POINTS,
        structure: complete, extremes: true, columns: complete ? null : dragColumns()}),
    });
    body = await response.json();
  } catch (error) {
    body = {error: `no answer from the explorer (${error}); is 'bondlift explore' still running?`};
    response = {ok: false, status: 0};
  }
  clearTimeout(slow);
  const answered = performance.now();
  // the design changed meanwhile runs while this answer is drawn (the worker would idle)
  state.inFlight = false;
  if (state.pending) simulate();
  if (response.ok) {
    // the mechanism stays at the instant it showed (the rows sent differ between runs)
    const at = state.last ? state.last.series.time[state.frame] : 0, times = body.series.time;
    let k = 0;
    while (k < times.length - 1 && Math.abs(times[k + 1] - at) <= Math.abs(times[k] - at)) k++;
    state.frame = state.frame > 0 ? k : 0;
    state.last = body;
    if (complete) state.columns = Object.keys(body.series);
    showError(null);
    // every plot drawn (a drag step's lines in the next frame); a newer answer's lines
    // drawn first interrupt them (Plotly rejects the older animation): drawn all the same
    await draw(body, complete).catch(() => null);
    const elapsed = performance.now() - started;
    state.stats.drawn += 1; state.stats.lastMs = elapsed; state.stats.serverMs = body.seconds * 1000;
    state.stats.fetchMs = answered - started; state.stats.drawMs = performance.now() - answered;
    if (!state.inFlight) setStatus("ok", `simulated and drawn in ${elapsed.toFixed(0)} ms ` +
      `(server ${(body.seconds * 1000).toFixed(0)} ms; ${body.rows.sent} of ${body.rows.total} rows drawn)`);
  } else {
    state.stats.errors += 1;
    showError(body);
    const kind = response.status === 408 ? "stopped by the time limit" :
      response.status === 422 ? "the run failed" : "not simulated";
    setStatus("error", `${kind}; the plots show the last design that ran`);
  }
}


function dragColumns() {
  // while dragging, the pin forces (half the columns) only when their plot is in view:
  // otherwise it is drawn when the slider is let go
  if (!state.columns) return null;
  return state.columns.filter((c) => !c.startsWith("pin_force_") || visible.has("plot-pins"));
}

function setStatus(kind, text) { const s = $("status"); s.dataset.state = kind; s.textContent = text; }

function showError(body) {
  const box = $("error");
  document.querySelectorAll(".control.invalid").forEach((row) => row.classList.remove("invalid"));
  if (!body) { box.hidden = true; box.textContent = ""; return; }
  box.hidden = false;
  box.textContent = `bondlift: error: ${body.error}`;
  const where = (body.where || "").split(": ").pop().replace(/^scissor_lift\./, "");
  for (const c of state.controls) {
    if (where === c.key || where.endsWith("." + c.key) || where.startsWith(c.key)) {
      const row = document.querySelector(`.control[data-key="${c.key}"]`);
      if (row) row.classList.add("invalid");
    }
  }
}

// ------------------------------------------------------------------ numbers
const METRICS = [
  ["peak_motor_torque", "Peak motor torque", "N·m", 1, "time_of_peak_motor_torque"],
  ["rms_motor_torque", "RMS motor torque", "N·m", 1],
  ["peak_motor_current", "Peak current", "A", 1, "time_of_peak_motor_current"],
  ["peak_electrical_power", "Peak electrical power", "kW", 1e-3, "time_of_peak_electrical_power"],
  ["peak_platform_speed", "Peak platform speed", "m/s", 1, "time_of_peak_platform_speed"],
  ["overshoot", "Overshoot", "%", 1],
  ["settling_time_2pct", "Settling time (2 %)", "s", 1],
  ["final_error", "Final height error", "mm", 1e3],
  ["energy_drawn", "Energy drawn", "kJ", 1e-3],
  ["peak_cylinder_pressure", "Peak cylinder pressure", "bar", 1e-5],
  ["peak_pump_power", "Peak pump power", "kW", 1e-3],
];

function drawMetrics(summary) {
  const cards = [];
  for (const [key, name, unit, scale, when] of METRICS) {
    if (summary[key] === undefined || summary[key] === null) continue;
    const at = when && summary[when] !== null && summary[when] !== undefined ?
      `at t = ${fmt(summary[when])} s` : "";
    cards.push(`<div class="metric" data-metric="${key}"><div class="name">${name}</div>` +
      `<div class="value">${fmt(summary[key] * scale)} <small>${unit}</small></div>` +
      `<div class="when">${at}</div></div>`);
  }
  if (summary.structure) state.structure = summary.structure;
  const quick = !summary.structure;
  const pins = (summary.structure || state.structure || {}).pin_forces || {};
  let worst = null;
  for (const [joint, entry] of Object.entries(pins)) {
    if (!worst || entry.max_force > worst[1].max_force) worst = [joint, entry];
  }
  if (worst) {
    cards.push(`<div class="metric" data-metric="max_pin_force"><div class="name">Largest pin force</div>` +
      `<div class="value">${fmt(worst[1].max_force / 1e3)} <small>kN</small></div>` +
      `<div class="when">${worst[0]} at t = ${fmt(worst[1].time)} s${quick ? " (updates on release)" : ""}</div></div>`);
  }
  $("metrics").innerHTML = cards.join("");
}

function drawWarnings(warnings) {
  const box = $("warnings");
  if (!warnings.length) { box.hidden = true; return; }
  box.hidden = false;
  box.innerHTML = `<b>${warnings.length} warning${warnings.length > 1 ? "s" : ""}</b><ul>` +
    warnings.map((w) => `<li>${w.replace(/&/g, "&amp;").replace(/</g, "&lt;")}</li>`).join("") + "</ul>";
}

// ------------------------------------------------------------------ plots
const CONFIG = {displaylogo: false, responsive: true, modeBarButtonsToRemove: ["lasso2d", "select2d"]};
function layout(title, ytitle, extra = {}) {
  return Object.assign({
    title: {text: title, font: {size: 13}, x: 0.02, y: 0.97}, margin: {l: 58, r: 12, t: 28, b: 36},
    xaxis: {title: {text: "time (s)", standoff: 4}, zeroline: false},
    yaxis: {title: {text: ytitle}, zeroline: false}, legend: {orientation: "h", y: 1.13, x: 1, xanchor: "right"},
    font: {size: 11}, paper_bgcolor: "#fff", plot_bgcolor: "#fff", uirevision: "keep",
    shapes: state.last && state.frame > 0 ? [nowLine()] : [],
  }, extra);
}
const line = (x, y, name, color, extra = {}) => Object.assign(
  {x, y, name, type: "scatter", mode: "lines", line: {color, width: 1.6}}, extra);
const marker = (t, v, name, color) => ({x: [t], y: [v], name, type: "scatter", mode: "markers",
  marker: {color, size: 8, symbol: "x"}, cliponaxis: false, hovertemplate: `${name}: %{y:.4g} at t = %{x:.4g} s<extra></extra>`});

function nowLine() {
  const t = state.last ? state.last.series.time[state.frame] : 0;
  return {type: "line", xref: "x", yref: "paper", x0: t, x1: t, y0: 0, y1: 1, line: {color: "#999", width: 1, dash: "dot"}};
}

// While a slider is dragged only the plots in view are redrawn at once; the others follow
// when the drag pauses (or when they scroll into view): the numbers never wait for them.
const visible = new Set();
const deferred = new Map();
let deferTimer = null;
const observer = new IntersectionObserver((entries) => {
  for (const entry of entries) {
    if (entry.isIntersecting) {
      visible.add(entry.target.id);
      if (deferred.has(entry.target.id)) flushPlot(entry.target.id);
    } else visible.delete(entry.target.id);
  }
});
document.querySelectorAll(".plot").forEach((div) => observer.observe(div));

function flushPlot(id) {
  const [traces, lay] = deferred.get(id);
  deferred.delete(id);
  redraw(id, traces, lay, false);
}
function flushDeferred() {
  if (state.inFlight) { deferTimer = setTimeout(flushDeferred, 200); return; }
  for (const id of [...deferred.keys()]) flushPlot(id);
}

// A drag step redraws a plot's lines only (Plotly.animate without a redraw: no axes,
// legend or layout rebuilt; a third of Plotly.react's time). Its axis ranges are fixed
// while what it draws fits them; when a line leaves them or shrinks to under half of them
// they are set again (Plotly.relayout of the ranges alone, about as quick), 15 % to spare
// each side and 50 % on a side a line left by (it moves on that way as the drag goes on).
// A complete run (a slider let go, a typed value) draws every plot afresh with Plotly's
// own autoscaling.
const FAST = {transition: {duration: 0}, frame: {duration: 0, redraw: false}, mode: "immediate"};
const AXES = [["xaxis", "x"], ["yaxis", "y"], ["yaxis2", "y2"]];

function extents(traces, lay) {
  // per axis, what must be seen: the layout's own range where it gives one, else the data's
  const found = {};
  for (const [name, ref] of AXES) {
    const given = lay[name] && lay[name].range;
    if (given) { found[name] = given.slice(); continue; }
    let low = Infinity, high = -Infinity;
    for (const trace of traces) {
      const on = ref[0] === "x" ? (trace.xaxis || "x") : (trace.yaxis || "y");
      if (on !== ref) continue;
      for (const v of ref[0] === "x" ? trace.x : trace.y) {
        if (v !== null && isFinite(v)) { if (v < low) low = v; if (v > high) high = v; }
      }
    }
    if (low <= high) found[name] = [low, high];
  }
  return found;
}

function fits(fixed, wanted) {
  for (const [name, [low, high]] of Object.entries(wanted)) {
    const range = fixed[name];
    if (!range) return false;
    const span = range[1] - range[0], edge = name === "xaxis" ? 0 : 0.02 * span;
    if (low < range[0] + edge || high > range[1] - edge || (high - low) < 0.5 * span) return false;
  }
  return Object.keys(fixed).length === Object.keys(wanted).length;
}

function ranges(div, wanted) {
  const fixed = {};
  for (const [name, [low, high]] of Object.entries(wanted)) {
    const span = (high - low) || Math.abs(high) || 1, old = div.fixed && div.fixed[name];
    const below = old && low < old[0] ? 0.5 : 0.15, above = old && high > old[1] ? 0.5 : 0.15;
    fixed[name] = name === "xaxis" ? [low, high] : [low - below * span, high + above * span];
  }
  return fixed;
}

function redraw(id, traces, lay, dragging) {
  const div = $(id);
  watchZoom(div);
  if (!dragging) {
    // autoscaled again: the drag's ranges were set by relayout, which uirevision keeps
    // as it keeps a zoom, so a plot the drag ranged starts a new revision (a zoom the
    // user made, where no drag ranged the plot since, is kept)
    if (div.fixed) div.revision = (div.revision || 0) + 1;
    div.fixed = null; state.stats.afresh += 1;
    return Plotly.react(div, traces, Object.assign({}, lay, {uirevision: div.revision || 0}), CONFIG);
  }
  const wanted = extents(traces, lay);
  const same = div.data && div.data.length === traces.length &&
    traces.every((trace, i) => (div.data[i].type || "scatter") === trace.type &&
      (div.data[i].yaxis || "y") === (trace.yaxis || "y"));
  if (!same) {   // other lines than those drawn (a first drawing, a motor added): afresh
    div.fixed = ranges(div, wanted);
    const axes = Object.assign({}, lay);
    for (const [name, range] of Object.entries(div.fixed)) {
      axes[name] = Object.assign({}, lay[name] || {}, {range, autorange: false});
    }
    axes.uirevision = div.revision || 0;
    state.stats.afresh += 1;
    return Plotly.react(div, traces, axes, CONFIG);
  }
  const lines = () => Plotly.animate(div, {data: traces.map((trace) => trace.customdata ?
    {x: trace.x, y: trace.y, customdata: trace.customdata} : {x: trace.x, y: trace.y}),
  traces: traces.map((_, i) => i)}, FAST);
  state.stats.linesOnly += 1;
  if (div.zoomed || (div.fixed && fits(div.fixed, wanted))) return lines();  // the user's zoom stays
  div.fixed = ranges(div, wanted);
  const update = {};
  for (const [name, range] of Object.entries(div.fixed)) update[`${name}.range`] = range;
  state.stats.ranged += 1;
  div.ranging = true;
  return Plotly.relayout(div, update).then(() => { div.ranging = false; return lines(); });
}

function watchZoom(div) {
  // a zoom or pan of the user's ('plotly_relayout' not of this script): the drag keeps it;
  // a double click (autoscale) gives the plot back to the drag's ranges
  if (div.watched || !div.on) return;
  div.watched = true;
  div.on("plotly_relayout", (change) => {
    if (div.ranging) return;
    const keys = Object.keys(change || {});
    if (keys.some((k) => /axis\d*\.autorange$/.test(k) && change[k])) div.zoomed = false;
    else if (keys.some((k) => /axis\d*\.range/.test(k))) div.zoomed = true;
  });
}

function draw(body, every = true) {
  const s = body.series, summary = body.summary, t = s.time;
  const drawing = [];
  $("lift-name").textContent = `${body.lift} — ${summary.scenario || ""}`;
  drawMetrics(summary);
  drawWarnings(body.warnings);
  const motor = s.motor_torque && s.motor_torque.some((v) => v !== null);
  const react = (id, traces, lay) => {
    if (every || visible.has(id) || !$(id).data) { deferred.delete(id); drawing.push(redraw(id, traces, lay, !every)); }
    else deferred.set(id, [traces, lay]);
  };
  react("plot-height", [
    line(t, s.platform_height, "platform height", "#2563eb"),
    ...(motor ? [line(t, s.reference_height, "reference", "#9ca3af", {line: {color: "#9ca3af", dash: "dash", width: 1.2}})] : []),
  ], layout("Platform height", "H (m)"));
  react("plot-slider", [line(t, s.slider_position, "slider position s", "#d97706"),
    ...(s.actuator_length ? [line(t, s.actuator_length, "actuator length", "#7c3aed")] : [])],
  layout("Driving link (slider) / actuator", "m"));
  react("plot-velocity", [line(t, s.platform_velocity, "platform", "#2563eb"),
    line(t, s.slider_velocity, "slider", "#d97706"),
    ...(summary.peak_platform_speed ? [marker(summary.time_of_peak_platform_speed,
      peakSigned(s.platform_velocity, summary.peak_platform_speed),
      "peak |v| (continuous)", "#b42318")] : [])],
  layout("Velocity", "m/s"));
  react("plot-acceleration", [line(t, s.platform_acceleration, "platform", "#2563eb"),
    line(t, s.slider_acceleration, "slider", "#d97706")], layout("Acceleration", "m/s²"));
  if (motor) {
    const rated = (body.limits || {}).rated_torque;
    react("plot-motor", [line(t, s.motor_torque, "torque", "#b42318"),
      marker(summary.time_of_peak_motor_torque, peakSigned(s.motor_torque, summary.peak_motor_torque), "peak (continuous)", "#7f1d1d"),
      ...(rated ? [line([t[0], t[t.length - 1]], [rated, rated], "rated", "#6b7280", {type: "scatter", line: {dash: "dot", color: "#6b7280"}})] : [])],
    layout("Motor torque", "torque (N·m)"));
    react("plot-voltage", [line(t, s.motor_voltage, "voltage (V)", "#059669"),
      line(t, s.motor_current, "current (A)", "#2563eb", {yaxis: "y2"})],
    layout("Motor voltage and current", "voltage (V)", {yaxis2: {title: {text: "current (A)"}, overlaying: "y", side: "right", zeroline: false}, margin: {l: 58, r: 52, t: 28, b: 36}}));
    const rpm = s.motor_speed.map((w) => w * 60 / (2 * Math.PI));
    // the envelope's stall torque can dwarf the path: scale to the path and its peak
    const torques = s.motor_torque.filter((v) => v !== null);
    const high = Math.max(...torques, summary.peak_motor_torque || 0), low = Math.min(0, ...torques);
    const speeds = rpm.filter((v) => isFinite(v));
    react("plot-torque-speed", [line(rpm, s.motor_torque, "operating path", "#2563eb", {customdata: t,
      hovertemplate: "%{x:.0f} rpm, %{y:.3g} N·m at t = %{customdata:.3g} s<extra></extra>"}),
      {x: [rpm[0]], y: [s.motor_torque[0]], type: "scatter", mode: "markers", name: "start", cliponaxis: false,
        marker: {color: "#059669", size: 8}},
      {x: [rpm[rpm.length - 1]], y: [s.motor_torque[rpm.length - 1]], type: "scatter", mode: "markers", cliponaxis: false,
        name: "end", marker: {color: "#1d2433", size: 8, symbol: "square"}},
      ...envelopes(body.limits || {})],
    layout("Torque-speed plane", "torque (N·m)", {
      xaxis: {title: {text: "motor speed (rpm)", standoff: 4}, zeroline: true,
        range: [Math.min(0, ...speeds) * 1.1, Math.max(...speeds, 1) * 1.15]},
      yaxis: {title: {text: "torque (N·m)"}, range: [low - 0.1 * (high - low), high + 0.25 * (high - low)]}}));
  } else {
    const force = s.actuator_force || s.slider_drive_force;
    react("plot-motor", [line(t, force, "drive force", "#b42318")], layout("Drive force", "N"));
    react("plot-voltage", s.cylinder_pressure ? [line(t, s.cylinder_pressure.map((p) => p / 1e5), "cylinder pressure", "#059669")] : [],
      layout("Cylinder pressure", "bar"));
    react("plot-torque-speed", s.pump_flow ? [line(t, s.pump_flow.map((q) => q * 6e4), "pump", "#2563eb"),
      line(t, s.valve_flow.map((q) => q * 6e4), "lowering valve", "#d97706")] : [], layout("Flows", "L/min"));
  }
  const pins = Object.keys(s).filter((c) => c.startsWith("pin_force_")).map((c) => c.replace(/^pin_force_/, "").replace(/_[xy]$/, ""));
  const joints = [...new Set(pins)];
  if (joints.length || every) {   // a drag step leaves them out while their plot is hidden
    const palette = ["#2563eb", "#d97706", "#059669", "#b42318", "#7c3aed", "#0891b2", "#be185d", "#4d7c0f", "#92400e", "#334155"];
    react("plot-pins", joints.map((joint, i) => {
      const x = s[`pin_force_${joint}_x`], y = s[`pin_force_${joint}_y`];
      const r = t.map((_, k) => Math.hypot(x ? x[k] || 0 : 0, y ? y[k] || 0 : 0) / 1e3);
      return line(t, r, joint, palette[i % palette.length]);
    }), layout("Pin forces (resultant of x and y)", "kN", {legend: {orientation: "v", x: 1.01, y: 1}}));
  } else deferred.delete("plot-pins");
  clearTimeout(deferTimer);
  if (deferred.size) deferTimer = setTimeout(flushDeferred, 200);
  state.frame = Math.min(state.frame, t.length - 1);
  drawMechanism();
  const rows = body.rows;
  $("footer").textContent = `${rows.sent} of ${rows.total} output points drawn` +
    (rows.extremes ? ` (each column's highest and lowest of every ${rows.stride} kept)` :
      rows.stride > 1 ? ` (every ${rows.stride})` : "") +
    `; peaks marked × come from the continuous solution, as in summary.json. Solver: ` +
    `${summary.solver ? summary.solver.steps || "" : ""} steps. Status: ${summary.status}.`;
  return Promise.all(drawing);
}

function envelopes(limits) {
  const rpm = (w) => w * 60 / (2 * Math.PI);
  const traces = [];
  if (limits.peak) traces.push(line(limits.peak.speed.map(rpm), limits.peak.torque, "voltage/current limit", "#b42318", {type: "scatter", line: {dash: "dash", color: "#b42318", width: 1.2}}));
  if (limits.continuous) traces.push(line(limits.continuous.speed.map(rpm), limits.continuous.torque, "rated (continuous)", "#6b7280", {type: "scatter", line: {dash: "dot", color: "#6b7280", width: 1.2}}));
  return traces;
}

function peakSigned(values, magnitude) {
  // the summary gives |peak|: draw it on the side of the series where it lies
  let best = 0;
  for (const v of values) if (v !== null && Math.abs(v) > Math.abs(best)) best = v;
  return best < 0 ? -magnitude : magnitude;
}

// ------------------------------------------------------------------ mechanism
function drawMechanism() {
  const body = state.last;
  if (!body) return;
  const m = body.mechanism, s = body.series, k = state.frame;
  const theta = s.link_angle[k], L = m.link_length, n = m.stages;
  const c = Math.cos(theta) * L, h = Math.sin(theta) * L;
  const width = L * 1.45, height = m.max_height * 1.08 + 0.3 * L;
  const scale = Math.min(400 / width, 400 / height);
  const X = (x) => 20 + (x + 0.1 * L) * scale, Y = (y) => 380 - y * scale;
  const parts = [];
  parts.push(`<line x1="0" y1="${Y(0)}" x2="400" y2="${Y(0)}" stroke="#475569" stroke-width="2"/>`);
  for (let i = 0; i < 40; i++) parts.push(`<line x1="${i * 10}" y1="${Y(0)}" x2="${i * 10 - 6}" y2="${Y(0) + 6}" stroke="#94a3b8"/>`);
  for (let i = 0; i < n; i++) {
    parts.push(`<line x1="${X(0)}" y1="${Y(i * h)}" x2="${X(c)}" y2="${Y((i + 1) * h)}" stroke="#2563eb" stroke-width="5" stroke-linecap="round"/>`);
    parts.push(`<line x1="${X(c)}" y1="${Y(i * h)}" x2="${X(0)}" y2="${Y((i + 1) * h)}" stroke="#d97706" stroke-width="5" stroke-linecap="round"/>`);
    parts.push(`<circle cx="${X(c / 2)}" cy="${Y((i + 0.5) * h)}" r="3.5" fill="#1e293b"/>`);
  }
  const top = n * h;
  parts.push(`<rect x="${X(-0.05 * L)}" y="${Y(top) - 9}" width="${(1.1 * L) * scale}" height="9" fill="#334155" rx="2"/>`);
  const load = m.load_position;
  parts.push(`<rect x="${X(load) - 14}" y="${Y(top) - 33}" width="28" height="24" fill="#94a3b8" stroke="#475569" rx="2"/>`);
  parts.push(`<rect x="${X(c) - 10}" y="${Y(0) - 8}" width="20" height="8" fill="#d97706"/>`);
  parts.push(`<circle cx="${X(0)}" cy="${Y(0)}" r="5" fill="#1e293b"/>`);
  if (m.actuator) {
    const [[x0, z0], [x1, z1]] = m.actuator;
    parts.push(`<line x1="${X(x0[k])}" y1="${Y(z0[k])}" x2="${X(x1[k])}" y2="${Y(z1[k])}" stroke="#7c3aed" stroke-width="7" stroke-linecap="round" opacity="0.85"/>`);
  }
  // above the load (beside it, a lift of many stages drawn small ran the text over the box)
  parts.push(`<text x="${X(load)}" y="${Math.max(12, Y(top) - 39)}" font-size="12" fill="#1d2433" text-anchor="middle">H = ${fmt(s.platform_height[k], 4)} m</text>`);
  $("mechanism").innerHTML = parts.join("");
  $("anim-time").textContent = `t = ${fmt(s.time[k], 3)} s`;
  const end = s.time[s.time.length - 1] || 1;   // the scrub bar is of time (rows are uneven)
  $("scrub").value = Math.round(1000 * s.time[k] / end);
}

function markTime() {
  // the mechanism's instant on the time plots, once the animation rests
  for (const id of TIME_PLOTS) {
    const div = $(id);
    if (div && div.layout) Plotly.relayout(div, {shapes: [nowLine()]});
  }
}
const TIME_PLOTS = ["plot-height", "plot-slider", "plot-velocity", "plot-acceleration", "plot-motor", "plot-voltage", "plot-pins"];

function play() {
  if (!state.last) return;
  state.playing = !state.playing;
  $("play").innerHTML = state.playing ? "&#10074;&#10074;" : "&#9654;";
  const t = state.last.series.time, duration = t[t.length - 1];
  let startedAt = performance.now() - (t[state.frame] / Math.max(duration, 1e-9)) * Math.min(8000, duration * 1000);
  const step = (now) => {
    if (!state.playing || !state.last) return;
    const times = state.last.series.time;
    const span = Math.min(8000, times[times.length - 1] * 1000);   // at most 8 s of wall time
    const at = ((now - startedAt) / span) * times[times.length - 1];
    if (at >= times[times.length - 1]) { state.frame = times.length - 1; state.playing = false;
      $("play").innerHTML = "&#9654;"; drawMechanism(); markTime(); return; }
    let k = state.frame; while (k < times.length - 1 && times[k + 1] <= at) k++; if (times[k] > at) k = 0;
    while (k < times.length - 1 && times[k + 1] <= at) k++;
    state.frame = k; drawMechanism(); requestAnimationFrame(step);
  };
  if (state.playing) { if (state.frame >= t.length - 1) { state.frame = 0; startedAt = performance.now(); } requestAnimationFrame(step); }
  else { drawMechanism(); markTime(); }
}

// ------------------------------------------------------------------ sizing, download
async function sizing() {
  const button = $("sizing");
  button.disabled = true; button.textContent = "Sizing...";
  try {
    const response = await fetch("/api/sizing", {method: "POST", headers: {"Content-Type": "application/json"},
      body: JSON.stringify({overrides: state.overrides})});
    const body = await response.json();
    if (!response.ok) { showError(body); return; }
    const ok = body.rows.filter((r) => r.peak_motor_torque !== null);
    const lengths = ok.map((r) => r.link_length);
    $("sizing-card").hidden = false;
    const failed = body.rows.filter((r) => r.peak_motor_torque === null).map((r) => `${fmt(r.link_length)} m: ${r.status}`);
    Plotly.react($("plot-sizing"), [
      line(lengths, ok.map((r) => r.peak_motor_torque), "peak torque", "#b42318", {type: "scatter", mode: "lines+markers"}),
      line(lengths, ok.map((r) => r.rms_motor_torque), "RMS torque", "#2563eb", {type: "scatter", mode: "lines+markers"}),
      ...(ok[0] && ok[0].static_holding_torque !== null ? [line(lengths, ok.map((r) => r.static_holding_torque), "static holding torque (closed form)", "#6b7280", {type: "scatter", line: {dash: "dot", color: "#6b7280"}})] : []),
    ], layout(`Sizing: motor torque against link length (design: L = ${fmt(body.link_length)} m)` +
      (failed.length ? ` — ${failed.length} length(s) failed` : ""), "torque (N·m)", {
      xaxis: {title: {text: "link length L (m)", standoff: 4}},
      shapes: [{type: "line", xref: "x", yref: "paper", x0: body.link_length, x1: body.link_length, y0: 0, y1: 1, line: {color: "#999", dash: "dot"}}],
    }), CONFIG);
    $("sizing-card").scrollIntoView({behavior: "smooth", block: "nearest"});
  } finally { button.disabled = false; button.textContent = "Sizing curve"; }
}

async function download() {
  const response = await fetch("/api/lift", {method: "POST", headers: {"Content-Type": "application/json"},
    body: JSON.stringify({overrides: state.overrides})});
  if (!response.ok) { showError(await response.json()); return; }
  const text = await response.text();
  const name = (state.last ? state.last.lift : "lift").replace(/[^A-Za-z0-9_.-]/g, "_");
  const link = document.createElement("a");
  link.href = URL.createObjectURL(new Blob([text], {type: "application/yaml"}));
  link.download = `${name}.yaml`;
  document.body.appendChild(link); link.click(); link.remove();
}

async function start() {
  const response = await fetch("/api/controls");
  const body = await response.json();
  state.controls = body.controls;
  $("lift-name").textContent = `${body.lift} (${body.label})`;
  buildControls(body.controls);
  schedule();
}

$("reset").addEventListener("click", () => { state.overrides = {}; buildControls(state.controls); schedule(); });
$("sizing").addEventListener("click", sizing);
$("download").addEventListener("click", download);
$("play").addEventListener("click", play);
$("scrub").addEventListener("input", () => {
  if (!state.last) return;
  const times = state.last.series.time, at = Number($("scrub").value) / 1000 * times[times.length - 1];
  let k = 0;
  while (k < times.length - 1 && times[k + 1] <= at) k++;
  state.frame = k;
  drawMechanism();
  markTime();
});
start();
