// The live view: one section per device, fed by the calibration notifications that
// `imucalctl web` relays from the daemon's watch stream as Server-Sent Events (/events).
// Each estimate is drawn over capture time with its ±σ band; the numbers, progress, coverage
// and needs are those of the latest calibration object (docs/contracts.md §3).
"use strict";

const kAxes = ["x", "y", "z"];
const kMaxPoints = 4000;  // per plot; older points are thinned by half beyond it
const kDegPerRad = 180 / Math.PI;
const kKinds = [
  ["gyro_scale", "gyro scale"],
  ["gyro_misalignment", "gyro misalignment"],
  ["gyro_offset", "gyro offset"],
  ["accel_offset", "accel offset"],
  ["accel_scale", "accel scale"],
  ["accel_misalignment", "accel misalignment"],
  ["hard_iron", "hard iron"],
  ["soft_iron", "soft iron"],
];
const kColours = ["#d62728", "#2ca02c", "#1f77b4"];

const devices = new Map();

function element(tag, attributes = {}, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attributes)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

// A number cell that also carries the exact value, for programs that read the page.
function numberCell(key, value, digits) {
  const td = element("td", { "data-key": key });
  if (typeof value === "number") {
    td.dataset.value = String(value);
    td.textContent = value.toFixed(digits);
  } else {
    td.textContent = "-";
  }
  return td;
}

class History {
  constructor() {
    this.time = [];
    this.series = [];  // per plot: [value[], upper[], lower[]]
  }
  push(time_s, values) {
    if (this.time.length && time_s < this.time[this.time.length - 1]) this.clear();  // a restart
    this.time.push(time_s);
    values.forEach(([v, s], i) => {
      if (!this.series[i]) this.series[i] = [[], [], []];
      this.series[i][0].push(v);
      this.series[i][1].push(v + s);
      this.series[i][2].push(v - s);
    });
    if (this.time.length > kMaxPoints) this.thin();
  }
  thin() {
    const keep = (a) => a.filter((_, k) => k % 2 === 0);
    this.time = keep(this.time);
    this.series = this.series.map((s) => s.map(keep));
  }
  clear() {
    this.time = [];
    this.series = [];
  }
}

function makePlot(container, title, axis, unit) {
  const box = element("div", { class: "plot", "data-plot": title });
  box.append(element("h3", {}, `${title} ${kAxes[axis]} (${unit})`));
  container.append(box);
  const colour = kColours[axis];
  const opts = {
    width: 420,
    height: 170,
    legend: { show: false },
    scales: { x: { time: false } },
    axes: [{ label: "capture time (s)" }, { size: 70 }],
    series: [
      {},
      { label: "estimate", stroke: colour, width: 1.5 },
      { label: "+σ", stroke: "transparent" },
      { label: "−σ", stroke: "transparent" },
    ],
    bands: [{ series: [2, 3], fill: colour + "33" }],
  };
  return { box, plot: new uPlot(opts, [[], [], [], []], box) };
}

class DeviceView {
  constructor(name) {
    this.name = name;
    this.history = new History();
    this.root = element("section", { class: "device", id: `device-${name}`, "data-device": name });
    this.title = element("h2", {}, name);
    this.summary = element("div", { class: "summary" });
    this.needs = element("div", { class: "needs", "data-role": "needs" });
    this.grid = element("div", { class: "grid" });
    this.estimates = element("table", { "data-role": "estimates" });
    this.progress = element("table", { "data-role": "progress" });
    this.coverage = element("div", { class: "coverage", "data-role": "coverage" });
    const right = element("div");
    right.append(this.progress, this.coverage);
    this.grid.append(this.estimates, right);
    this.plotBox = element("div", { class: "plots" });
    this.plots = [];
    for (let i = 0; i < 3; ++i) this.plots.push(makePlot(this.plotBox, "scale", i, "1"));
    for (let i = 0; i < 3; ++i) this.plots.push(makePlot(this.plotBox, "offset", i, "deg/s"));
    this.root.append(this.title, this.summary, this.needs, this.grid, this.plotBox);
  }

  update(c) {
    const sigma = (key, i) => (Array.isArray(c[key]) ? c[key][i] : 0);
    const values = [];
    for (let i = 0; i < 3; ++i) values.push([c.scale[i], sigma("scale_sigma", i)]);
    for (let i = 0; i < 3; ++i)
      values.push([c.bias_radps[i] * kDegPerRad, sigma("bias_sigma_radps", i) * kDegPerRad]);
    this.history.push(c.time_s, values);
    this.plots.forEach(({ box, plot }, k) => {
      const s = this.history.series[k];
      plot.setData([this.history.time, s[0], s[1], s[2]]);
      box.dataset.points = String(this.history.time.length);
    });
    this.root.dataset.points = String(this.history.time.length);
    this.renderSummary(c);
    this.renderNeeds(c);
    this.renderEstimates(c);
    this.renderProgress(c);
    this.renderCoverage(c);
  }

  renderSummary(c) {
    this.summary.replaceChildren();
    const state = element("span", { class: c.converged ? "converged-yes" : "converged-no", "data-key": "converged",
                                    "data-value": String(c.converged) },
                          c.converged ? "converged" : "not converged");
    this.summary.append(`${c.method} / ${c.model} / ${c.reference} · `, state,
                        ` · ${c.samples} samples · ${c.time_s.toFixed(1)} s of capture`);
    this.summary.dataset.samples = String(c.samples);
  }

  renderNeeds(c) {
    this.needs.replaceChildren();
    const needs = Array.isArray(c.needs) ? c.needs : [];
    this.needs.classList.toggle("done", needs.length === 0);
    if (needs.length === 0) {
      this.needs.append("Calibrated: every parameter has reached its target.");
      return;
    }
    this.needs.append(element("strong", {}, "Next:"));
    const list = element("ul");
    for (const n of needs) list.append(element("li", { "data-code": n.code }, n.text));
    this.needs.append(list);
    if (typeof c.eta_s === "number") this.needs.append(`Settles in about ${Math.round(c.eta_s)} s.`);
  }

  renderEstimates(c) {
    this.estimates.replaceChildren();
    const head = element("tr");
    for (const h of ["axis", "scale", "± σ", "offset (rad/s)", "± σ", "observable"]) head.append(element("th", {}, h));
    const thead = element("thead");
    thead.append(head);
    const body = element("tbody");
    for (let i = 0; i < 3; ++i) {
      const row = element("tr");
      row.append(element("td", {}, kAxes[i]), numberCell(`scale.${i}`, c.scale[i], 6),
                 numberCell(`scale_sigma.${i}`, c.scale_sigma[i], 6), numberCell(`bias_radps.${i}`, c.bias_radps[i], 6),
                 numberCell(`bias_sigma_radps.${i}`, c.bias_sigma_radps[i], 6),
                 element("td", {}, c.observable && c.observable[i] ? "yes" : "no"));
      body.append(row);
    }
    if (c.accel) this.referenceRows(body, "accel offset (m/s²)", "accel.bias_mps2", c.accel.bias_mps2, c.accel.bias_sigma_mps2, 4);
    if (c.mag) this.referenceRows(body, "hard iron (µT)", "mag.hard_iron_uT", c.mag.hard_iron_uT, c.mag.hard_iron_sigma_uT, 2);
    this.estimates.append(thead, body);
  }

  referenceRows(body, title, key, value, sigma, digits) {
    const caption = element("tr");
    caption.append(element("th", { colspan: "6" }, title));
    body.append(caption);
    for (let i = 0; i < 3; ++i) {
      const row = element("tr");
      row.append(element("td", {}, kAxes[i]), numberCell(`${key}.${i}`, value[i], digits),
                 numberCell(`${key}_sigma.${i}`, sigma[i], digits), element("td"), element("td"), element("td"));
      body.append(row);
    }
  }

  renderProgress(c) {
    this.progress.replaceChildren();
    const progress = c.progress || {};
    const head = element("tr");
    for (const h of ["progress", ...kAxes]) head.append(element("th", {}, h));
    this.progress.append(head);
    for (const [key, label] of kKinds) {
      if (!Array.isArray(progress[key])) continue;
      const row = element("tr", { "data-kind": key });
      row.append(element("td", {}, label));
      for (let i = 0; i < 3; ++i) {
        const share = Math.max(0, Math.min(1, progress[key][i]));
        const cell = element("td", { "data-key": `progress.${key}.${i}`, "data-value": String(progress[key][i]) });
        const bar = element("span", { class: "bar" });
        const fill = element("span");
        fill.style.width = `${(share * 100).toFixed(0)}%`;
        bar.append(fill);
        cell.append(bar, ` ${(share * 100).toFixed(0)} %`);
        row.append(cell);
      }
      this.progress.append(row);
    }
  }

  renderCoverage(c) {
    const cov = c.coverage;
    if (!cov) {
      this.coverage.textContent = "";
      return;
    }
    const turned = kAxes.map((a, i) => `${a} ${(cov.rotation_rad[i] * kDegPerRad).toFixed(0)}°`).join(", ");
    let text = `Turned ${turned}; ${cov.static_poses} static pose(s)`;
    if (typeof cov.field_sphere === "number") text += `; field sphere ${(cov.field_sphere * 100).toFixed(0)} %`;
    if (cov.since_rest_s >= 5) text += `; last rest ${cov.since_rest_s.toFixed(0)} s ago`;
    this.coverage.textContent = text;
  }
}

function onCalibration(c) {
  if (!c || typeof c.device !== "string") return;
  let view = devices.get(c.device);
  if (!view) {
    const main = document.getElementById("devices");
    if (devices.size === 0) main.replaceChildren();
    view = new DeviceView(c.device);
    devices.set(c.device, view);
    main.append(view.root);
  }
  view.update(c);
}

function connect() {
  const status = document.getElementById("connection");
  const events = new EventSource("events");
  events.onopen = () => {
    status.dataset.state = "open";
    status.textContent = "live";
  };
  events.onerror = () => {
    status.dataset.state = "closed";
    status.textContent = "disconnected, retrying…";
  };
  events.addEventListener("calibration", (e) => onCalibration(JSON.parse(e.data)));
}

// For programs that drive the page (the browser test): what each device's plots hold.
window.imucalView = {
  points: (device) => (devices.has(device) ? devices.get(device).history.time.length : 0),
  // the latest point of each plot: scale x, y, z, then offset x, y, z (deg/s)
  lastPlotted: (device) =>
    devices.has(device) ? devices.get(device).history.series.map((s) => s[0][s[0].length - 1]) : [],
};
connect();
