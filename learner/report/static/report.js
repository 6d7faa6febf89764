// The interactive run report: everything is drawn from the JSON block #run-data
// (learner/report/page_data.py documents its fields and units).
"use strict";

const DATA = JSON.parse(document.getElementById("run-data").textContent);
const CENTI = 100;
const MILLI = 1000;
const PX = 40; // pixels per metre on the field, as msl_env.render draws it
const GRASS = "#1e7832", LINE = "#ebebeb", NET = "#c8c8c8", BALL = "#ff8c00";
const PALETTE = ["#c0392b", "#2471a3", "#b7950b", "#17a589", "#7d3c98", "#ca6f1e", "#566573"];
const MARKS = {
  A: "#b0b0b0", A_hat: "#c0392b", threshold: "#222", phase: "#2471a3",
  remarkable: "#c0392b", kick: "#e67e22", entry: "#1e8449", cursor: "#111",
};

function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") node.className = v;
    else if (k === "text") node.textContent = v;
    else node.setAttribute(k, v);
  }
  for (const child of children) node.append(child);
  return node;
}

function table(head, rows, attrs = {}) {
  const t = el("table", attrs);
  t.append(el("tr", {}, ...head.map((h) => el("th", { text: h }))));
  for (const row of rows) t.append(row);
  return t;
}

function fmt(x, digits = 2) {
  return x === null || x === undefined ? "–" : Number(x).toFixed(digits);
}

function goals(list) {
  return list.map(([name, goal]) => `${name}: ${goal}`).join("\n");
}

// ------------------------------------------------------------------------------ page head
function header() {
  const run = DATA.run;
  const nav = el("nav", {}, el("a", { href: "#table-one", text: "Table I" }));
  for (const b of DATA.behaviors) nav.append(el("a", { href: `#behavior-${b.name}`, text: b.name }));
  if (DATA.sweep) nav.append(el("a", { href: "#sweep", text: "sweep" }));
  return [
    el("h1", { text: `Learning soccer behaviours by watching: ${run.folder}` }),
    el("p", { class: "muted", text:
      `Behaviours ${run.behaviors.join(", ") || "none yet"}; seed ${run.seed}; ` +
      `wall time ${Math.round(run.seconds)} s. The numbers are those of summary.json; ` +
      "report.md holds them as text." }),
    nav,
  ];
}

function tableOne() {
  const rows = DATA.table_one.map((r) => el("tr", { "data-paper": r.paper },
    el("td", { class: "paper", text: r.paper }),
    el("td", { style: "white-space:pre", text: r.paper_goals.map(([k, v]) => `${k} = ${v}`).join("\n") }),
    el("td", { class: "ours", text: r.ours || "no match" }),
    el("td", { style: "white-space:pre", text: goals(r.goals) })));
  const modules = DATA.modules.map((m) => el("tr", { "data-module": m.name },
    el("td", { text: m.name }), el("td", { text: m.behavior }),
    el("td", { style: "white-space:pre", text: goals(m.goals) }),
    el("td", { class: "num", text: fmt(m.information, 4) }),
    el("td", { class: "num", text: fmt(m.recurrence) })));
  return el("section", { id: "table-one" },
    el("h2", { text: "Discovered modules beside the paper's Table I" }),
    el("div", { class: "side-by-side" },
      table(["paper module", "paper: variable = goal", "ours", "our variables (goal, role)"], rows,
        { id: "table-one-table" }),
      table(["module", "behaviour", "variables (goal, role)", "information (nats)", "recurrence"],
        modules, { id: "modules-table" })),
    el("p", { class: "muted", text: "Roles: reach = changed on the way in, keep = held all " +
      "along, any = Table I's arbitrary." }));
}

// ------------------------------------------------------------------------------- plotting
// A 2D plot area inside a canvas: data ranges to pixels, axes with a few round ticks.
class Plot {
  constructor(ctx, box, x0, x1, y0, y1) {
    Object.assign(this, { ctx, box, x0, x1, y0, y1 });
  }
  x(v) { return this.box.left + (v - this.x0) / (this.x1 - this.x0 || 1) * this.box.width; }
  y(v) { return this.box.top + this.box.height - (v - this.y0) / (this.y1 - this.y0 || 1) * this.box.height; }
  invertX(px) { return this.x0 + (px - this.box.left) / this.box.width * (this.x1 - this.x0); }
  axes(xLabel, yLabel, xScale = 1) {
    const { ctx, box } = this;
    ctx.save();
    ctx.strokeStyle = "#888"; ctx.fillStyle = "#444"; ctx.lineWidth = 1; ctx.font = "11px sans-serif";
    ctx.strokeRect(box.left, box.top, box.width, box.height);
    ctx.textAlign = "center"; ctx.textBaseline = "top";
    for (const v of ticks(this.x0 * xScale, this.x1 * xScale)) {
      const px = this.x(v / xScale);
      ctx.beginPath(); ctx.moveTo(px, box.top + box.height); ctx.lineTo(px, box.top + box.height + 4); ctx.stroke();
      ctx.fillText(String(+v.toPrecision(6)), px, box.top + box.height + 5);
    }
    ctx.fillText(xLabel, box.left + box.width / 2, box.top + box.height + 18);
    ctx.textAlign = "right"; ctx.textBaseline = "middle";
    for (const v of ticks(this.y0, this.y1)) {
      const py = this.y(v);
      ctx.beginPath(); ctx.moveTo(box.left - 4, py); ctx.lineTo(box.left, py); ctx.stroke();
      ctx.fillText(String(+v.toPrecision(6)), box.left - 6, py);
    }
    ctx.translate(12, box.top + box.height / 2); ctx.rotate(-Math.PI / 2);
    ctx.textAlign = "center"; ctx.fillText(yLabel, 0, 0);
    ctx.restore();
  }
  line(xs, ys, colour, width = 1.5) {
    const { ctx } = this;
    ctx.save(); ctx.strokeStyle = colour; ctx.lineWidth = width; ctx.beginPath();
    xs.forEach((v, i) => (i ? ctx.lineTo(this.x(v), this.y(ys[i])) : ctx.moveTo(this.x(v), this.y(ys[i]))));
    ctx.stroke(); ctx.restore();
  }
}

function ticks(lo, hi, count = 6) {
  if (!(hi > lo)) return [lo];
  const raw = (hi - lo) / count, mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw);
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9; v += step) out.push(v);
  return out;
}

function legend(items) {
  return el("div", { class: "legend" }, ...items.map(([colour, text, dot]) =>
    el("span", {}, el("i", { class: dot ? "dot" : "", style: `background:${colour}` }), text)));
}

// ------------------------------------------------------------------------- episode player
// One behaviour's recorded episodes on a canvas field, its attention timeline under it, and one
// cursor (the sample shown) that the slider, the timeline and playback all move.
class Player {
  constructor(behavior) {
    this.b = behavior;
    const f = behavior.field;
    this.halfX = f.length / 2 + f.margin;
    this.halfY = f.width / 2 + f.margin;
    this.field = el("canvas", { class: "field", width: 2 * this.halfX * PX, height: 2 * this.halfY * PX });
    this.timeline = el("canvas", { class: "timeline", width: this.field.width, height: 210 });
    this.picker = el("select", { class: "episode", "aria-label": "episode" });
    behavior.episodes.forEach((ep, i) => this.picker.append(el("option", { value: i,
      text: `episode ${i} (${ep.success ? "success" : "no result"}, ${(ep.samples * behavior.dt).toFixed(1)} s)` })));
    this.button = el("button", { class: "play", type: "button", text: "Play" });
    this.slider = el("input", { class: "scrub", type: "range", min: 0, max: 0, step: 1, value: 0, "aria-label": "sample" });
    this.clock = el("span", { class: "time" });
    this.speed = el("select", { class: "speed", "aria-label": "speed" });
    for (const s of [0.25, 0.5, 1, 2, 4]) this.speed.append(el("option", { value: s, text: `${s}x`, ...(s === 1 ? { selected: "" } : {}) }));
    this.picker.addEventListener("change", () => this.load(+this.picker.value));
    this.button.addEventListener("click", () => (this.playing ? this.pause() : this.play()));
    this.slider.addEventListener("input", () => { this.pause(); this.show(+this.slider.value); });
    const scrub = (event) => {
      const r = this.timeline.getBoundingClientRect();
      const px = (event.clientX - r.left) * (this.timeline.width / r.width);
      this.pause();
      this.show(Math.round(this.plot.invertX(px)));
    };
    this.timeline.addEventListener("pointerdown", (e) => { this.dragging = true; this.timeline.setPointerCapture(e.pointerId); scrub(e); });
    this.timeline.addEventListener("pointermove", (e) => this.dragging && scrub(e));
    this.timeline.addEventListener("pointerup", () => (this.dragging = false));
    this.playing = false;
    this.node = el("div", { class: "player" },
      el("div", { class: "controls" }, this.picker, this.button, this.slider, this.speed, this.clock),
      this.field, this.timeline, legend([
        [MARKS.A, "A (eq. 5)"], [MARKS.A_hat, "Â (eq. 9)"], [MARKS.threshold, "threshold"],
        [MARKS.remarkable, "remarkable point", true], [MARKS.phase, "true phase boundary"],
        [MARKS.kick, "recognised kick", true], [MARKS.entry, "goal entry of a known module", true],
        [MARKS.cursor, "cursor (drag to scrub)"],
      ]));
    this.load(0);
  }

  load(index) {
    this.pause();
    this.ep = this.b.episodes[index];
    this.slider.max = this.ep.samples - 1;
    this.background = this.drawTimeline();
    this.show(0);
  }

  play() {
    if (this.t >= this.ep.samples - 1) this.t = 0;
    this.playing = true;
    this.button.textContent = "Pause";
    let last = performance.now(), t = this.t;
    const tick = (now) => {
      if (!this.playing) return;
      t += (now - last) / 1000 / this.b.dt * +this.speed.value;
      last = now;
      if (t >= this.ep.samples - 1) { this.show(this.ep.samples - 1); this.pause(); return; }
      this.show(t);
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }

  pause() {
    this.playing = false;
    this.button.textContent = "Play";
  }

  // the sample t (fractional while playing) on the field, the slider, the clock and the timeline
  show(t) {
    this.t = Math.max(0, Math.min(this.ep.samples - 1, t));
    const sample = Math.round(this.t);
    this.slider.value = sample;
    const phase = this.phaseAt(sample);
    this.clock.textContent = `t = ${(this.t * this.b.dt).toFixed(2)} s, sample ${sample}` + (phase ? `, ${phase}` : "");
    this.drawField(this.t, sample, phase);
    const ctx = this.timeline.getContext("2d");
    ctx.putImageData(this.background, 0, 0);
    const x = this.plot.x(this.t);
    ctx.save(); ctx.strokeStyle = MARKS.cursor; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(x, this.plot.box.top); ctx.lineTo(x, this.plot.box.top + this.plot.box.height); ctx.stroke();
    ctx.restore();
  }

  phaseAt(sample) {
    let phase = "";
    for (const [t, name] of this.ep.phases) if (t <= sample) phase = name;
    return phase;
  }

  // the stored states, every `stride` samples, interpolated at t: [x, y, heading] per robot, ball x, y
  pose(t) {
    const s = this.ep.states, n = 11, frames = s.length / n, f = t / this.b.stride;
    const i = Math.min(Math.floor(f), frames - 1), j = Math.min(i + 1, frames - 1), a = Math.min(f - i, 1);
    const out = [];
    for (let k = 0; k < n; k++) {
      let p = s[i * n + k], q = s[j * n + k];
      if (k < 9 && k % 3 === 2) { // a heading: the short way round
        const turn = Math.PI * 2 * CENTI;
        q = p + ((((q - p) % turn) + turn * 1.5) % turn) - turn / 2;
      }
      out.push((p + a * (q - p)) / CENTI);
    }
    return out;
  }

  px(x, y) { return [(x + this.halfX) * PX, (this.halfY - y) * PX]; }

  drawField(t, sample, phase) {
    const ctx = this.field.getContext("2d"), f = this.b.field;
    const hl = f.length / 2, hw = f.width / 2;
    ctx.fillStyle = GRASS; ctx.fillRect(0, 0, this.field.width, this.field.height);
    ctx.strokeStyle = LINE; ctx.lineWidth = 2;
    ctx.strokeRect(...this.px(-hl, hw), f.length * PX, f.width * PX);
    ctx.beginPath(); ctx.moveTo(...this.px(0, hw)); ctx.lineTo(...this.px(0, -hw)); ctx.stroke();
    ctx.beginPath(); ctx.arc(...this.px(0, 0), f.centre_circle * PX, 0, 2 * Math.PI); ctx.stroke();
    const [depth, half] = f.goal_area;
    for (const side of [-1, 1]) {
      const gx = side * hl, gy = f.goal_width / 2, back = gx + side * f.goal_depth;
      ctx.strokeStyle = NET; ctx.lineWidth = 3;
      this.path(ctx, [[gx, gy], [back, gy], [back, -gy], [gx, -gy]]);
      ctx.strokeStyle = LINE; ctx.lineWidth = 2;
      this.path(ctx, [[gx, half], [gx - side * depth, half], [gx - side * depth, -half], [gx, -half]]);
      ctx.fillStyle = "#fafafa";
      for (const py of [-gy, gy]) this.disc(ctx, gx, py, Math.max(2 / PX, f.post_radius));
    }
    const p = this.pose(t);
    ["passer", "receiver", "observer"].forEach((agent, k) => {
      if (!this.ep.present[k]) return;
      const [x, y, h] = p.slice(3 * k, 3 * k + 3);
      ctx.fillStyle = DATA.colours[agent];
      this.disc(ctx, x, y, f.robot_radius);
      ctx.strokeStyle = "#141414"; ctx.lineWidth = 2; ctx.stroke();
      ctx.lineWidth = 3; this.path(ctx, [[x, y], [x + 0.25 * Math.cos(h), y + 0.25 * Math.sin(h)]]);
      ctx.strokeStyle = "#fafafa"; ctx.lineWidth = 4;
      const ka = f.kick_half_angle;
      this.path(ctx, [-ka, ka].map((d) => [x + 0.27 * Math.cos(h + d), y + 0.27 * Math.sin(h + d)]));
      const label = agent === "passer" ? (phase || (this.b.people.includes("passer") ? "person" : "")) : "";
      if (label) {
        const [cx, cy] = this.px(x, y);
        ctx.fillStyle = "#fff"; ctx.font = "15px sans-serif"; ctx.textBaseline = "top";
        ctx.fillText(label, cx + f.robot_radius * PX + 3, cy - f.robot_radius * PX);
      }
    });
    ctx.fillStyle = BALL;
    this.disc(ctx, p[9], p[10], Math.max(3 / PX, f.ball_radius));
    const recent = Object.entries(this.ep.events)
      .filter(([, at]) => at.some((s) => s <= sample && sample - s < 10)).map(([name]) => name);
    ctx.fillStyle = "#fff"; ctx.font = "15px sans-serif"; ctx.textBaseline = "top";
    ctx.fillText(`${this.b.name} #${this.picker.value}  t=${(t * this.b.dt).toFixed(2)} s  ${recent.join(" ")}`, 8, 6);
  }

  path(ctx, points) {
    ctx.beginPath();
    points.forEach(([x, y], i) => (i ? ctx.lineTo(...this.px(x, y)) : ctx.moveTo(...this.px(x, y))));
    ctx.stroke();
  }

  disc(ctx, x, y, r) {
    ctx.beginPath(); ctx.arc(...this.px(x, y), r * PX, 0, 2 * Math.PI); ctx.fill();
  }

  // A, Â, the threshold and every marked sample of the episode; returns the pixels, so that the
  // cursor is drawn over a copy
  drawTimeline() {
    const c = this.timeline, ctx = c.getContext("2d"), ep = this.ep, b = this.b;
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, c.width, c.height);
    const A = (ep.A || []).map((v) => v / MILLI), Ah = (ep.A_hat || []).map((v) => v / MILLI);
    const top = Math.max(b.threshold, ...A, ...Ah) * 1.08;
    const box = { left: 46, top: 10, width: c.width - 58, height: c.height - 46 };
    this.plot = new Plot(ctx, box, 0, Math.max(ep.samples - 1, 1), 0, top);
    Object.assign(c.dataset, { plotLeft: box.left, plotWidth: box.width }); // where time runs, in canvas pixels
    const plot = this.plot, ts = A.map((_, i) => i);
    ctx.save(); ctx.setLineDash([5, 4]); ctx.strokeStyle = MARKS.phase; ctx.fillStyle = MARKS.phase; ctx.font = "11px sans-serif";
    for (const [t, name] of ep.phases) {
      if (t === 0) continue;
      ctx.beginPath(); ctx.moveTo(plot.x(t), box.top); ctx.lineTo(plot.x(t), box.top + box.height); ctx.stroke();
      ctx.save(); ctx.translate(plot.x(t) + 3, box.top + 4); ctx.rotate(Math.PI / 2); ctx.fillText(name, 0, 0); ctx.restore();
    }
    ctx.restore();
    plot.line(ts, A, MARKS.A, 1);
    plot.line(ts, Ah, MARKS.A_hat, 1.6);
    ctx.save(); ctx.setLineDash([2, 3]); ctx.strokeStyle = MARKS.threshold;
    ctx.beginPath(); ctx.moveTo(box.left, plot.y(b.threshold)); ctx.lineTo(box.left + box.width, plot.y(b.threshold)); ctx.stroke();
    ctx.restore();
    const dots = (samples, colour, y) => {
      ctx.fillStyle = colour;
      for (const t of samples || []) { ctx.beginPath(); ctx.arc(plot.x(t), y(t), 3.5, 0, 2 * Math.PI); ctx.fill(); }
    };
    dots(ep.remarkable, MARKS.remarkable, (t) => plot.y(Ah[t] ?? 0));
    dots(ep.kicks, MARKS.kick, () => box.top + box.height - 6);
    dots(ep.goal_entries, MARKS.entry, () => box.top + box.height - 14);
    plot.axes(`time (s; ${b.dt * 1000} ms per sample)`, "attention", b.dt);
    return ctx.getImageData(0, 0, c.width, c.height);
  }
}

// -------------------------------------------------------------------------- one behaviour
function behaviorSection(b) {
  const section = el("section", { class: "behavior", id: `behavior-${b.name}`, "data-behavior": b.name },
    el("h2", { text: b.name }));
  const by = b.people && b.people.length ? `taught by a person (${b.people.join(", ")})` : "scripted demonstrators";
  section.append(el("p", { text:
    `${b.episodes.length} demonstrations, ${by}. Repertoire before watching: ` +
    `${b.existing.join(", ") || "empty"}; new modules: ${b.new.join(", ") || "none"}` +
    (b.stable_since ? `; the choice stopped changing after episode ${b.stable_since}.` : ".") }));
  if (b.nothing_new_because) section.append(el("p", { text: `No new module: ${b.nothing_new_because}.` }));
  section.append(el("p", { text: `Inferred result (the hierarchy's reward): ${b.result ? goals(b.result).replace(/\n/g, "; ") : "none"}.` }));
  const seg = b.segmentation;
  section.append(el("p", { class: "muted", text: seg
    ? `Remarkable points against the true phase boundaries (within ${seg.margin_s} s): precision ` +
      `${fmt(seg.precision)}, recall ${fmt(seg.recall)}, F1 ${fmt(seg.f1)} (${seg.boundaries} boundaries).`
    : "The demonstrator's phases are unknown (a person, or a policy that reports none): no segmentation score." }));
  if (b.episodes.length) section.append(new Player(b).node);
  section.append(el("h3", { text: "Success rates" }));
  if (b.success.length) {
    const rows = b.success.map((r) => el("tr", { "data-learner": r.learner },
      el("td", { text: r.learner }), el("td", { class: "num successes", text: r.successes }),
      el("td", { class: "num trials", text: r.trials }), el("td", { class: "num rate", text: fmt(r.rate) })));
    section.append(table(["learner", "successes", "trials", "rate"], rows, { class: "success", "data-behavior": b.name }),
      el("p", { class: "muted", text: `Env steps to acquire ${b.name}: ${b.env_steps}.` }));
  } else {
    section.append(el("p", { class: "muted", text: "Nothing was evaluated for this behaviour: no module was trained and no hierarchy integrated." }));
  }
  if (b.not_integrated_because) section.append(el("p", { text: `Not integrated: ${b.not_integrated_because}.` }));
  if (b.curves.some((c) => c.x.length)) section.append(el("h3", { text: "Learning curves" }), curves(b.curves));
  if (b.media.length) {
    section.append(el("h3", { text: "The learned behaviours" }),
      el("div", { class: "gifs" }, ...b.media.map((src) => el("img", { src, alt: src }))));
  }
  if (b.figures && b.figures.length) {
    section.append(el("h3", { text: "The paper's figures, from this run" }),
      el("div", { class: "figures" }, ...b.figures.map((src) => el("img", { src, alt: src }))));
  }
  return section;
}

function curves(list) {
  const c = el("canvas", { class: "curves", width: 640, height: 260 }), ctx = c.getContext("2d");
  const xs = list.flatMap((k) => k.x);
  const plot = new Plot(ctx, { left: 50, top: 10, width: c.width - 64, height: c.height - 46 }, 0, Math.max(...xs, 1), 0, 1);
  ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, c.width, c.height);
  plot.axes("env steps", "success rate");
  list.forEach((k, i) => {
    plot.line(k.x, k.y, PALETTE[i % PALETTE.length], 2);
    ctx.fillStyle = PALETTE[i % PALETTE.length];
    k.x.forEach((x, j) => { ctx.beginPath(); ctx.arc(plot.x(x), plot.y(k.y[j]), 3, 0, 2 * Math.PI); ctx.fill(); });
  });
  return el("div", {}, c, legend(list.map((k, i) => [PALETTE[i % PALETTE.length], k.name])));
}

// -------------------------------------------------------------------------------- a sweep
function sweepSection(s) {
  const stat = (m) => (m ? `${fmt(m.mean, 3)} ± ${fmt(m.sd, 3)} (${fmt(m.low, 3)}–${fmt(m.high, 3)}, n ${m.n})` : "–");
  const keys = s.varied.filter((k) => k !== "seed");
  const groups = s.groups.map((g) => el("tr", {},
    ...keys.map((k) => el("td", { text: JSON.stringify(g.settings[k]) })),
    el("td", { class: "num", text: g.runs.length }),
    ...s.metrics.map((m) => el("td", { class: "num", "data-metric": m, text: stat(g.metrics[m]) }))));
  const runs = s.runs.map((r) => el("tr", {}, el("td", { text: r.folder }),
    ...s.varied.map((k) => el("td", { text: JSON.stringify(r.settings[k]) })),
    ...s.metrics.map((m) => el("td", { class: "num", text: r.metrics[m] === null || r.metrics[m] === undefined ? "–" : String(+Number(r.metrics[m]).toPrecision(4)) }))));
  return el("section", { id: "sweep" }, el("h2", { text: "Sweep" }),
    el("p", { text: s.description || `${s.runs.length} runs` }),
    el("p", { class: "muted", text: "Each row pools the runs that differ only in their seed: mean ± sd (range, runs that measured it)." }),
    table([...keys, "runs", ...s.metrics], groups, { id: "sweep-groups" }),
    el("h3", { text: "Every run" }),
    table(["folder", ...s.varied, ...s.metrics], runs, { id: "sweep-runs" }));
}

const main = document.getElementById("report");
main.append(...header(), tableOne(), ...DATA.behaviors.map(behaviorSection));
if (DATA.sweep) main.append(sweepSection(DATA.sweep));
document.title = `run report: ${DATA.run.folder}`;
