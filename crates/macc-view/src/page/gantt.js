// The per-robot timeline (Gantt) under the 3D view: one row per robot, one bar per run of steps
// in which the robot does the same kind of thing (enters or exits, moves, carries a block,
// places, picks up, waits in the world; nothing while it is at the depot), the rounds marked,
// and a cursor at the step the 3D view shows. A click on the chart shows that step.
//
// A round is a span of steps between two instants at which every robot is at the depot: how the
// low level builds a plan, round after round, as far as its post-optimisation leaves the rounds
// apart. Every bar carries data-robot, data-kind, data-start and data-end (steps [start, end)).
"use strict";
window.maccGantt = function (container, timeline, onPick) {
  var NS = "http://www.w3.org/2000/svg";
  var KINDS = {
    enter: { label: "enter / exit", color: "#2aa5a5" },
    move: { label: "move", color: "#9aa3b2" },
    carry: { label: "carry", color: "#e8833a" },
    place: { label: "place", color: "#d33d3d" },
    pickup: { label: "pick up", color: "#c2408f" },
    wait: { label: "wait in the world", color: "#d6dae2" },
  };
  var frames = timeline.frames;
  var makespan = timeline.makespan;
  var robots = frames.length ? frames[0].robots.length : 0;

  function kindOf(t, i) {
    var action = frames[t].actions[i] || "wait";
    var robot = frames[t].robots[i];
    var word = action.split(" ")[0];
    if (word === "enter" || word === "exit") return "enter";
    if (word === "place") return "place";
    if (word === "pickup") return "pickup";
    if (word === "move" || word === "turn") return robot.carrying ? "carry" : "move";
    return robot.at ? "wait" : null; // waiting at the depot draws nothing
  }

  var bars = [];
  for (var i = 0; i < robots; i++) {
    var open = null;
    for (var t = 0; t < makespan; t++) {
      var k = kindOf(t, i);
      if (open && open.kind === k) { open.end = t + 1; continue; }
      if (open) bars.push(open);
      open = k ? { robot: i, kind: k, start: t, end: t + 1 } : null;
    }
    if (open) bars.push(open);
  }

  // Steps at which every robot is at the depot and some robot enters next: the rounds' starts.
  var rounds = [];
  var atDepot = function (t) { return frames[t].robots.every(function (r) { return !r.at; }); };
  for (var s = 0; s < makespan; s++) {
    if (atDepot(s) && !atDepot(s + 1)) rounds.push(s);
  }

  var ROW = 12, LABEL = 34, TOP = 16;
  var height = TOP + robots * ROW + 4;
  container.innerHTML = "";
  var legend = document.createElement("div");
  legend.className = "gantt-legend";
  Object.keys(KINDS).forEach(function (k) {
    var item = document.createElement("span");
    var sw = document.createElement("i");
    sw.style.background = KINDS[k].color;
    item.appendChild(sw);
    item.appendChild(document.createTextNode(KINDS[k].label));
    legend.appendChild(item);
  });
  container.appendChild(legend);
  var svg = document.createElementNS(NS, "svg");
  svg.setAttribute("id", "gantt-chart");
  svg.setAttribute("height", String(height));
  container.appendChild(svg);

  function el(name, attrs, text) {
    var e = document.createElementNS(NS, name);
    Object.keys(attrs).forEach(function (a) { e.setAttribute(a, attrs[a]); });
    if (text !== undefined) e.textContent = text;
    svg.appendChild(e);
    return e;
  }
  var width = 0, cursor = null, step = 0;
  function x(t) { return LABEL + t * (width - LABEL - 6) / Math.max(1, makespan); }

  function draw() {
    width = Math.max(LABEL + 60, container.clientWidth || 600);
    svg.setAttribute("width", String(width));
    while (svg.firstChild) svg.removeChild(svg.firstChild);
    for (var r = 0; r < robots; r++) {
      el("text", { x: 2, y: TOP + r * ROW + ROW - 3, class: "gantt-robot" }, "R" + r);
    }
    bars.forEach(function (b) {
      var rect = el("rect", {
        x: x(b.start), y: TOP + b.robot * ROW + 1, width: Math.max(1, x(b.end) - x(b.start)),
        height: ROW - 2, fill: KINDS[b.kind].color, class: "gantt-bar",
        "data-robot": b.robot, "data-kind": b.kind, "data-start": b.start, "data-end": b.end,
      });
      var title = document.createElementNS(NS, "title");
      title.textContent = "robot " + b.robot + ": " + KINDS[b.kind].label + ", steps " + b.start + "–" + b.end;
      rect.appendChild(title);
    });
    rounds.forEach(function (t, k) {
      el("line", { x1: x(t), x2: x(t), y1: 2, y2: height, class: "gantt-round", "data-step": t });
      el("text", { x: x(t) + 2, y: 11, class: "gantt-round-label" }, "round " + (k + 1));
    });
    cursor = el("line", { x1: 0, x2: 0, y1: 0, y2: height, class: "gantt-cursor" });
    setStep(step);
  }
  function setStep(t) {
    step = t;
    if (cursor) {
      var px = x(t);
      cursor.setAttribute("x1", px);
      cursor.setAttribute("x2", px);
      cursor.setAttribute("data-step", t);
    }
  }
  svg.addEventListener("click", function (e) {
    var box = svg.getBoundingClientRect();
    var t = Math.round((e.clientX - box.left - LABEL) / (width - LABEL - 6) * makespan);
    onPick(Math.min(Math.max(t, 0), makespan));
  });
  draw();
  return {
    redraw: draw,
    setStep: setStep,
    status: function () {
      return {
        rows: robots,
        bars: bars.length,
        rounds: rounds.slice(),
        cursor: cursor ? Number(cursor.getAttribute("data-step")) : -1,
      };
    },
  };
};
