// The plots of `macc report --html`, drawn as SVG from the JSON in #macc-runs: the structures by
// status and failing stage, the distribution (CDF) of each stage's time and of the total, the sum
// of costs over its lower bound and, with anchors, our figures against the published planner's,
// structure by structure. Axes are log-scaled where the values span more than a decade. Every
// drawn mark carries its figure in data-* attributes, and #status reports what was drawn, so a
// headless browser can check the plots against the JSON lines.
(function () {
  "use strict";
  var data = JSON.parse(document.getElementById("macc-runs").textContent);
  var NS = "http://www.w3.org/2000/svg";
  var COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"];
  var W = 460, H = 300, M = { left: 56, right: 14, top: 14, bottom: 42 };
  var drawn = {};

  function el(name, attrs, parent) {
    var e = document.createElementNS(NS, name);
    Object.keys(attrs || {}).forEach(function (k) { e.setAttribute(k, attrs[k]); });
    if (parent) parent.appendChild(e);
    return e;
  }
  function text(parent, x, y, s, attrs) {
    var t = el("text", Object.assign({ x: x, y: y }, attrs || {}), parent);
    t.textContent = s;
    return t;
  }
  function figure(id, title, caption) {
    var fig = document.createElement("figure");
    fig.id = id;
    var h = document.createElement("h2");
    h.textContent = title;
    fig.appendChild(h);
    var svg = el("svg", { width: W, height: H, viewBox: "0 0 " + W + " " + H, role: "img" }, fig);
    if (caption) {
      var c = document.createElement("figcaption");
      c.textContent = caption;
      fig.appendChild(c);
    }
    document.getElementById("plots").appendChild(fig);
    return { fig: fig, svg: svg };
  }
  function label(v) {
    if (v === 0) return "0";
    var a = Math.abs(v);
    if (a >= 1000 || a < 0.01) return v.toExponential(0);
    return String(Math.round(v * 1000) / 1000);
  }
  // A scale from [lo, hi] to [a, b]; log when asked and the values are positive.
  function scale(lo, hi, a, b, log) {
    if (log) {
      var l0 = Math.floor(Math.log10(lo)), l1 = Math.ceil(Math.log10(hi));
      if (l1 === l0) l1 = l0 + 1;
      var f = function (v) { return a + (Math.log10(v) - l0) / (l1 - l0) * (b - a); };
      f.ticks = [];
      for (var p = l0; p <= l1; p++) f.ticks.push(Math.pow(10, p));
      f.log = true;
      return f;
    }
    if (hi === lo) { hi = lo + 1; }
    var step = Math.pow(10, Math.floor(Math.log10((hi - lo) / 5)));
    [1, 2, 5, 10].some(function (m) { if ((hi - lo) / (step * m) <= 6) { step *= m; return true; } return false; });
    var t0 = Math.floor(lo / step) * step, t1 = Math.ceil(hi / step) * step;
    var g = function (v) { return a + (v - t0) / (t1 - t0) * (b - a); };
    g.ticks = [];
    for (var t = t0; t <= t1 + step / 2; t += step) g.ticks.push(Math.round(t / step) * step);
    g.log = false;
    return g;
  }
  function wantsLog(values) {
    var pos = values.filter(function (v) { return v > 0; });
    if (pos.length < values.length || pos.length === 0) return false;
    return Math.max.apply(null, pos) / Math.min.apply(null, pos) > 10;
  }
  function extent(values) {
    return [Math.min.apply(null, values), Math.max.apply(null, values)];
  }
  function axes(svg, x, y, xlabel, ylabel) {
    var x0 = M.left, x1 = W - M.right, y0 = H - M.bottom, y1 = M.top;
    x.ticks.forEach(function (t) {
      var px = x(t);
      el("line", { x1: px, x2: px, y1: y0, y2: y1, class: "grid" }, svg);
      text(svg, px, y0 + 14, label(t), { "text-anchor": "middle" });
    });
    y.ticks.forEach(function (t) {
      var py = y(t);
      el("line", { x1: x0, x2: x1, y1: py, y2: py, class: "grid" }, svg);
      text(svg, x0 - 4, py + 4, label(t), { "text-anchor": "end" });
    });
    el("line", { x1: x0, x2: x1, y1: y0, y2: y0, class: "axis" }, svg);
    el("line", { x1: x0, x2: x0, y1: y0, y2: y1, class: "axis" }, svg);
    text(svg, (x0 + x1) / 2, H - 8, xlabel + (x.log ? " (log)" : ""), { "text-anchor": "middle" });
    text(svg, 12, (y0 + y1) / 2, ylabel + (y.log ? " (log)" : ""),
      { "text-anchor": "middle", transform: "rotate(-90 12 " + (y0 + y1) / 2 + ")" });
  }
  function legend(fig, names) {
    var div = document.createElement("div");
    div.className = "legend";
    names.forEach(function (n, i) {
      var s = document.createElement("span");
      var sw = document.createElement("i");
      sw.style.background = COLORS[i % COLORS.length];
      s.appendChild(sw);
      s.appendChild(document.createTextNode(n));
      div.appendChild(s);
    });
    fig.insertBefore(div, fig.querySelector("svg"));
  }
  function none(svg, why) {
    text(svg, W / 2, H / 2, why, { "text-anchor": "middle" });
  }

  var structures = data.structures;
  var solved = structures.filter(function (r) { return r.status === "solved"; });

  // 1. Structures by status, and the failures by stage.
  (function () {
    var f = figure("plot-status", "Structures by status and failing stage",
      structures.length + " structures; the failures are split by the stage that failed.");
    var bars = [];
    ["solved", "infeasible", "timeout", "out_of_memory", "error"].forEach(function (s) {
      var n = structures.filter(function (r) { return r.status === s; }).length;
      bars.push({ key: s, status: s, stage: "", count: n });
    });
    var fails = {};
    structures.forEach(function (r) {
      if (r.status !== "solved" && r.stage) {
        var k = r.stage + " " + r.status;
        fails[k] = fails[k] || { key: k, status: r.status, stage: r.stage, count: 0 };
        fails[k].count += 1;
      }
    });
    Object.keys(fails).sort().forEach(function (k) { bars.push(fails[k]); });
    var max = Math.max.apply(null, bars.map(function (b) { return b.count; }).concat([1]));
    var y = scale(0, max, H - M.bottom, M.top, false);
    var band = (W - M.left - M.right) / bars.length;
    var x = function (i) { return M.left + i * band; };
    x.ticks = [];
    axes(f.svg, { ticks: [], log: false }, y, "", "structures");
    drawn.status = {};
    bars.forEach(function (b, i) {
      var top = y(b.count), bottom = y(0);
      var r = el("rect", {
        x: x(i) + band * 0.15, width: band * 0.7, y: top, height: Math.max(0, bottom - top),
        fill: b.stage ? "#d62728" : (b.status === "solved" ? "#2ca02c" : "#ff7f0e"),
        class: "bar", "data-key": b.key, "data-status": b.status, "data-stage": b.stage,
        "data-count": b.count
      }, f.svg);
      el("title", {}, r).textContent = b.key + ": " + b.count;
      text(f.svg, x(i) + band / 2, top - 3, String(b.count), { "text-anchor": "middle" });
      text(f.svg, x(i) + band / 2, H - M.bottom + 14, b.key.replace("_", " "),
        { "text-anchor": "middle", "font-size": "10px" });
      drawn.status[b.key] = b.count;
    });
  })();

  // A CDF plot of several series of values.
  function cdf(id, title, caption, series, xlabel) {
    var f = figure(id, title, caption);
    var all = [];
    series.forEach(function (s) { all = all.concat(s.values); });
    drawn[id] = {};
    if (all.length === 0) { none(f.svg, "nothing solved"); return; }
    var log = wantsLog(all), e = extent(all);
    var x = scale(e[0], e[1], M.left, W - M.right, log);
    var y = scale(0, 1, H - M.bottom, M.top, false);
    axes(f.svg, x, y, xlabel, "fraction of the solved");
    legend(f.fig, series.map(function (s) { return s.name + " (" + s.values.length + ")"; }));
    series.forEach(function (s, i) {
      var v = s.values.slice().sort(function (a, b) { return a - b; });
      var pts = [];
      v.forEach(function (value, k) {
        pts.push(x(value) + "," + y(k / v.length));
        pts.push(x(value) + "," + y((k + 1) / v.length));
      });
      el("polyline", {
        points: pts.join(" "), class: "series", stroke: COLORS[i % COLORS.length],
        "data-series": s.name, "data-count": v.length, "data-values": v.join(" ")
      }, f.svg);
      drawn[id][s.name] = v.length;
    });
  }

  // 2. The distribution of each stage's time and of the total.
  (function () {
    var stages = ["high_level", "interface", "low_level", "validation", "total"];
    var series = stages.map(function (st) {
      return {
        name: st.replace("_", " "),
        values: solved.map(function (r) { return r.time_s[st]; })
          .filter(function (v) { return typeof v === "number" && v > 0; })
      };
    }).filter(function (s) { return s.values.length > 0; });
    cdf("plot-times", "Time per structure (CDF over the solved)",
      "For each time t, the fraction of the solved structures whose stage took at most t seconds.",
      series, "seconds");
  })();

  // 3. Sum of costs over its lower bound.
  (function () {
    var ratios = solved.filter(function (r) {
      return typeof r.sum_of_costs === "number" && typeof r.soc_lower_bound === "number" && r.soc_lower_bound > 0;
    }).map(function (r) { return r.sum_of_costs / r.soc_lower_bound; });
    cdf("plot-soc", "Sum of costs over its lower bound (CDF)",
      "1 means the plan's sum of costs equals the lower bound; the bound ignores the robots' conflicts.",
      [{ name: "sum of costs / bound", values: ratios }], "ratio");
  })();

  // 4. Against the published planner, structure by structure.
  function scatter(id, title, caption, points, what) {
    var f = figure(id, title, caption);
    drawn[id] = points.length;
    if (points.length === 0) { none(f.svg, "no structure solved by both"); return; }
    var all = [];
    points.forEach(function (p) { all.push(p.ours, p.theirs); });
    var log = wantsLog(all), e = extent(all);
    var x = scale(e[0], e[1], M.left, W - M.right, log);
    var y = scale(e[0], e[1], H - M.bottom, M.top, log);
    axes(f.svg, x, y, "published planner's " + what, "ours");
    var lo = x.ticks[0], hi = x.ticks[x.ticks.length - 1];
    el("line", { x1: x(lo), y1: y(lo), x2: x(hi), y2: y(hi), class: "diagonal" }, f.svg);
    points.forEach(function (p) {
      var c = el("circle", {
        cx: x(p.theirs), cy: y(p.ours), r: 3.5, class: "pt", fill: COLORS[0],
        "data-scenario": p.scenario, "data-ours": p.ours, "data-theirs": p.theirs
      }, f.svg);
      el("title", {}, c).textContent = p.scenario + ": ours " + p.ours + ", theirs " + p.theirs;
    });
  }
  if (data.anchors) {
    var byName = {};
    structures.forEach(function (r) { byName[r.scenario] = r; });
    var both = data.anchors.filter(function (a) {
      return a.solved && byName[a.structure] && byName[a.structure].status === "solved";
    });
    var pick = function (ours, theirs) {
      return both.filter(function (a) {
        return typeof theirs(a) === "number" && typeof ours(byName[a.structure]) === "number";
      }).map(function (a) {
        return { scenario: a.structure, ours: ours(byName[a.structure]), theirs: theirs(a) };
      });
    };
    scatter("plot-vs-time", "Total time against the published planner",
      "One point per structure solved by both; below the diagonal ours is faster.",
      pick(function (r) { return r.time_s.total; }, function (a) { return a.t_total_s; }), "seconds");
    scatter("plot-vs-makespan", "Makespan against the published planner",
      "One point per structure solved by both; below the diagonal ours is shorter.",
      pick(function (r) { return r.makespan; }, function (a) { return a.makespan; }), "makespan");
    scatter("plot-vs-soc", "Sum of costs against the published planner",
      "One point per structure solved by both; below the diagonal ours costs less.",
      pick(function (r) { return r.sum_of_costs; }, function (a) { return a.sum_of_costs; }), "sum of costs");
  }

  document.getElementById("title").textContent = data.title;
  var prov = document.getElementById("provenance");
  data.provenance.forEach(function (p) {
    var li = document.createElement("li");
    li.textContent = p;
    prov.appendChild(li);
  });
  document.getElementById("summary").textContent = data.summary;
  var status = document.getElementById("status");
  status.textContent = JSON.stringify({
    ready: true, errors: window.__maccErrors, structures: structures.length,
    solved: solved.length, plots: drawn,
    figures: document.querySelectorAll("figure").length
  });
  document.body.setAttribute("data-ready", "1");
})();
