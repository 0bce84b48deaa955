// The replay viewer: inflates the trace embedded in the page once, then draws
// one step at a time from its arrays. Nothing is fetched.
"use strict";

(function () {
  const root = document.getElementById("viewer");
  const $ = (id) => document.getElementById(id);

  // ---- decoding --------------------------------------------------------------

  const VIEWS = { int8: Int8Array, int16: Int16Array, int32: Int32Array, uint16: Uint16Array };

  async function inflate(base64) {
    if (typeof DecompressionStream === "undefined") {
      throw new Error("this browser cannot inflate the embedded data (no DecompressionStream): " +
        "open the page in a recent Chromium, Firefox or Safari");
    }
    const text = atob(base64);
    const bytes = new Uint8Array(text.length);
    for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
    return new Uint8Array(await new Response(stream).arrayBuffer());
  }

  // One array, time last: Int32Array for integers, Float32Array for the per-goal values.
  function unpack(buffer, header) {
    const View = VIEWS[header.dtype];
    const count = header.bytes / View.BYTES_PER_ELEMENT;
    const raw = new View(buffer.buffer, buffer.byteOffset + header.offset, count);
    if (header.dtype === "uint16") {
      const out = new Float32Array(count);
      const scale = (header.high - header.low) / 65535;
      for (let i = 0; i < count; i++) out[i] = header.low + raw[i] * scale;
      return out;
    }
    if (header.delta) {
      const length = header.shape[header.shape.length - 1];
      const out = new Int32Array(count);
      for (let series = 0, base = 0; base < count; series++, base += length) {
        let value = header.first[series];
        out[base] = value;
        for (let t = 1; t < length; t++) {
          value += raw[base + t];
          out[base + t] = value;
        }
      }
      return out;
    }
    return Int32Array.from(raw);
  }

  async function decode(payload) {
    const buffer = await inflate(payload.data);
    const arrays = {};
    for (const header of payload.arrays) arrays[header.name] = unpack(buffer, header);
    return arrays;
  }

  // ---- helpers -----------------------------------------------------------------

  // A count and its word, plural unless the count is 1 (viz.tables.plural).
  const plural = (count, word) => `${count} ${count === 1 ? word : word + "s"}`;
  const rgb = (c, alpha) => alpha === undefined ? `rgb(${c[0]},${c[1]},${c[2]})`
    : `rgba(${c[0]},${c[1]},${c[2]},${alpha})`;

  // Sorted steps at which a predicate holds, and a search for the next/previous one.
  function stepsWhere(steps, predicate) {
    const out = [];
    for (let t = 0; t < steps; t++) if (predicate(t)) out.push(t);
    return Int32Array.from(out);
  }
  function nextAfter(list, step) {
    let lo = 0, hi = list.length;
    while (lo < hi) { const mid = (lo + hi) >> 1; if (list[mid] <= step) lo = mid + 1; else hi = mid; }
    return lo < list.length ? list[lo] : -1;
  }
  function previousBefore(list, step) {
    let lo = 0, hi = list.length;
    while (lo < hi) { const mid = (lo + hi) >> 1; if (list[mid] < step) lo = mid + 1; else hi = mid; }
    return lo > 0 ? list[lo - 1] : -1;
  }

  function element(tag, className, text) {
    const node = document.createElement(tag);
    if (className) node.className = className;
    if (text !== undefined) node.textContent = text;
    return node;
  }

  // ---- the viewer ----------------------------------------------------------------

  function start(meta, A) {
    const steps = meta.steps, rows = meta.rows, cols = meta.cols;
    const goals = meta.goal_ids.length, objects = meta.mobj_ids.length;
    const colours = meta.colours;
    const kindRgb = meta.kinds.map((k) => k.rgb);
    const gripperNames = ["NONE", "PICK", "DROP"];
    const goalName = (g) => g >= 0 ? meta.goal_names[g] : "none";
    const goalId = (g) => g >= 0 ? meta.goal_ids[g] : "";

    $("title").textContent = `replay: ${meta.layout_name || "layout"} (${cols}x${rows})`;
    $("subtitle").textContent = `${plural(steps, "step")}, ` +
      (meta.has_mobjs ? plural(objects, "moving object") : "moving objects not saved in this trace") +
      `, ${plural(goals, "goal")}` +
      (meta.rule ? `, arbitration rule "${meta.rule}"` : "");

    // Goals: depth from goal_parents (parents come first).
    const depth = new Int32Array(goals);
    for (let g = 0; g < goals; g++) {
      const p = meta.goal_parents[g];
      depth[g] = p < 0 ? 0 : depth[p] + 1;
    }
    const tops = [];
    for (let g = 0; g < goals; g++) if (meta.goal_parents[g] < 0) tops.push(g);
    const goalColour = colours.goals;  // palette.goal_rgb: a goal's is its top-level goal's

    // ---- the grid canvas ------------------------------------------------------------
    const autoPx = Math.max(4, Math.min(36, Math.floor(Math.min(680 / cols, 560 / rows))));
    const marginLeft = 26, marginTop = 16;
    const dpr = window.devicePixelRatio || 1;
    const grid = $("grid");
    const ctx = grid.getContext("2d");
    const background = document.createElement("canvas");
    const bg = background.getContext("2d");
    const cells = A.layout_cells;
    let px = autoPx, gridWidth = 0, gridHeight = 0;
    const cellX = (c) => marginLeft + c * px, cellY = (r) => marginTop + r * px;

    // Sizes the grid for cellPx pixels a cell and draws the static layout once.
    function layoutGrid(cellPx) {
      px = cellPx;
      const tickEvery = px >= 16 ? 1 : px >= 9 ? 5 : 10;
      gridWidth = marginLeft + cols * px + 2;
      gridHeight = marginTop + rows * px + 2;
      grid.width = background.width = Math.round(gridWidth * dpr);
      grid.height = background.height = Math.round(gridHeight * dpr);
      grid.style.width = `${gridWidth}px`;
      grid.style.height = `${gridHeight}px`;
      grid.dataset.cellPx = String(px);
      grid.dataset.originX = String(marginLeft);
      grid.dataset.originY = String(marginTop);
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      bg.setTransform(dpr, 0, 0, dpr, 0, 0);
      bg.fillStyle = "#fafaf7";
      bg.fillRect(0, 0, gridWidth, gridHeight);
      for (let r = 0; r < rows; r++) {
        for (let c = 0; c < cols; c++) {
          bg.fillStyle = rgb(kindRgb[cells[r * cols + c]]);
          bg.fillRect(cellX(c), cellY(r), px, px);
        }
      }
      if (px >= 6) {
        bg.fillStyle = "rgba(0,0,0,0.08)";
        for (let r = 0; r <= rows; r++) bg.fillRect(marginLeft, cellY(r), cols * px, 1);
        for (let c = 0; c <= cols; c++) bg.fillRect(cellX(c), marginTop, 1, rows * px);
      }
      bg.fillStyle = "#fff";
      bg.font = `bold ${Math.max(7, Math.round(px * 0.7))}px system-ui, sans-serif`;
      bg.textAlign = "center";
      bg.textBaseline = "middle";
      for (let r = 0; r < rows; r++) {
        for (let c = 0; c < cols; c++) {
          const kind = meta.kinds[cells[r * cols + c]];
          if (kind.lettered) bg.fillText(kind.symbol, cellX(c) + px / 2, cellY(r) + px / 2 + 0.5);
        }
      }
      bg.fillStyle = "#6b6b70";
      bg.font = "10px system-ui, sans-serif";
      for (let c = 0; c < cols; c += tickEvery) bg.fillText(String(c), cellX(c) + px / 2, marginTop / 2);
      bg.textAlign = "right";
      for (let r = 0; r < rows; r += tickEvery) bg.fillText(String(r), marginLeft - 4, cellY(r) + px / 2);
    }
    layoutGrid(autoPx);
    const zoom = $("zoom");
    zoom.options[0].textContent = `fit (${autoPx} px)`;
    zoom.addEventListener("change", () => {
      layoutGrid(zoom.value === "fit" ? autoPx : Number(zoom.value));
      drawGrid(step);
    });

    // The legend of the grid.
    const legend = $("legend");
    const legendItem = (swatchStyle, swatchClass, label) => {
      const item = element("span");
      const swatch = element("span", `swatch ${swatchClass || ""}`);
      Object.assign(swatch.style, swatchStyle);
      item.append(swatch, document.createTextNode(label));
      legend.append(item);
    };
    for (const kind of meta.kinds) if (kind.shown) legendItem({ background: rgb(kind.rgb) }, "", `${kind.symbol} ${kind.name}`);
    legendItem({ background: rgb(colours.mobj) }, "round", "moving object");
    legendItem({ borderColor: rgb(colours.mobj) }, "dashed", "its predicted next cell");
    legendItem({ background: rgb(colours.robot) }, "round", "robot");
    legendItem({ background: rgb(colours.robot), boxShadow: `inset 0 0 0 3px ${rgb(colours.robot)}, inset 0 0 0 6px ${rgb(colours.item)}` }, "round", "robot with the item");
    legendItem({}, "dotted", "the cell it aims at (c')");
    legendItem({ background: "rgba(47,125,225,0.6)", height: "3px" }, "", "its last 40 steps");
    legendItem({ border: "2px solid #e00", background: "transparent" }, "round", "collision this step");
    legend.append(element("span", "note", "rows down, columns across: cells are (row, col)"));

    const TRAIL = 40;
    function drawGrid(t) {
      ctx.drawImage(background, 0, 0, gridWidth, gridHeight);
      const posR = A.position[t], posC = A.position[steps + t];
      // The robot's recent path.
      const from = Math.max(0, t - TRAIL);
      if (t > from) {
        ctx.strokeStyle = "rgba(47,125,225,0.6)";
        ctx.lineWidth = Math.max(1.5, px * 0.15);
        ctx.lineJoin = "round";
        ctx.beginPath();
        ctx.moveTo(cellX(A.position[steps + from]) + px / 2, cellY(A.position[from]) + px / 2);
        for (let s = from + 1; s <= t; s++) ctx.lineTo(cellX(A.position[steps + s]) + px / 2, cellY(A.position[s]) + px / 2);
        ctx.stroke();
      }
      // Predicted next cells of the moving objects the agent sees.
      ctx.setLineDash([Math.max(2, px / 5), Math.max(2, px / 6)]);
      ctx.lineWidth = Math.max(1, px / 10);
      ctx.strokeStyle = rgb(colours.mobj);
      for (let o = 0; o < objects; o++) {
        const pr = A.mobj_predicted[(o * 2) * steps + t], pc = A.mobj_predicted[(o * 2 + 1) * steps + t];
        if (pr < 0) continue;
        const inset = ctx.lineWidth;
        ctx.strokeRect(cellX(pc) + inset, cellY(pr) + inset, px - 2 * inset, px - 2 * inset);
        const r = A.mobj_cells[(o * 2) * steps + t], c = A.mobj_cells[(o * 2 + 1) * steps + t];
        if (r !== pr || c !== pc) {
          ctx.beginPath();
          ctx.moveTo(cellX(c) + px / 2, cellY(r) + px / 2);
          ctx.lineTo(cellX(pc) + px / 2, cellY(pr) + px / 2);
          ctx.stroke();
        }
      }
      // The cell the robot aims at.
      const aimR = A.intended[t], aimC = A.intended[steps + t];
      if ((aimR !== posR || aimC !== posC) && aimR >= 0 && aimR < rows && aimC >= 0 && aimC < cols) {
        ctx.setLineDash([Math.max(1, px / 8), Math.max(1, px / 8)]);
        ctx.strokeStyle = rgb(colours.robot);
        ctx.lineWidth = Math.max(1, px / 12);
        ctx.strokeRect(cellX(aimC) + 1, cellY(aimR) + 1, px - 2, px - 2);
      }
      ctx.setLineDash([]);
      // Moving objects.
      ctx.fillStyle = rgb(colours.mobj);
      for (let o = 0; o < objects; o++) {
        const r = A.mobj_cells[(o * 2) * steps + t], c = A.mobj_cells[(o * 2 + 1) * steps + t];
        ctx.beginPath();
        ctx.arc(cellX(c) + px / 2, cellY(r) + px / 2, px * 0.4, 0, 2 * Math.PI);
        ctx.fill();
      }
      if (px >= 16) {
        ctx.fillStyle = "#fff";
        ctx.font = `${Math.round(px * 0.45)}px system-ui, sans-serif`;
        ctx.textAlign = "center";
        ctx.textBaseline = "middle";
        for (let o = 0; o < objects; o++) {
          const r = A.mobj_cells[(o * 2) * steps + t], c = A.mobj_cells[(o * 2 + 1) * steps + t];
          ctx.fillText(String(meta.mobj_ids[o]), cellX(c) + px / 2, cellY(r) + px / 2 + 0.5);
        }
      }
      // The robot, with the item when it carries it.
      const x = cellX(posC) + px / 2, y = cellY(posR) + px / 2;
      ctx.fillStyle = rgb(colours.robot);
      ctx.beginPath();
      ctx.arc(x, y, px * 0.44, 0, 2 * Math.PI);
      ctx.fill();
      if (A.carrying[t]) {
        ctx.fillStyle = rgb(colours.item);
        ctx.beginPath();
        ctx.arc(x, y, px * 0.17, 0, 2 * Math.PI);
        ctx.fill();
      }
      if (px < 10) {
        // On small cells a ring around the robot finds it at a glance.
        ctx.lineWidth = 2;
        ctx.strokeStyle = "#fff";
        ctx.beginPath();
        ctx.arc(x, y, 9, 0, 2 * Math.PI);
        ctx.stroke();
        ctx.lineWidth = 1.5;
        ctx.strokeStyle = rgb(colours.robot);
        ctx.beginPath();
        ctx.arc(x, y, 10.5, 0, 2 * Math.PI);
        ctx.stroke();
      }
      if (A.collisions_mobj[t] > 0 || A.collisions_sobj[t] > 0) {
        ctx.strokeStyle = "#e00";
        ctx.lineWidth = Math.max(1.5, px / 8);
        ctx.beginPath();
        ctx.arc(x, y, px * 0.5, 0, 2 * Math.PI);
        ctx.stroke();
      }
    }

    // ---- the goals table ------------------------------------------------------------
    const tbody = $("goals").querySelector("tbody");
    const goalRows = [];
    const bars = [];
    const FIELDS = ["priority", "sensory_attention", "motor_attention", "boundary_attention"];
    const FIELD_CLASS = ["priority", "S", "M", "B"];
    let barScale = 1;
    if (meta.has_goal_values) {
      for (const f of FIELDS) for (let i = 0; i < A[f].length; i++) if (A[f][i] > barScale) barScale = A[f][i];
    }
    for (let g = 0; g < goals; g++) {
      const tr = element("tr", meta.goal_parents[g] < 0 ? "top" : "");
      tr.dataset.goal = meta.goal_ids[g];
      const name = element("td", "name", meta.goal_names[g]);
      name.style.paddingLeft = `${4 + depth[g] * 16}px`;
      name.title = meta.goal_ids[g];
      tr.append(name);
      const cellsOfRow = [];
      FIELDS.forEach((f, i) => {
        const td = element("td", i === 0 ? "value" : "small");
        const num = element("span", "num");
        const track = element("span", "track");
        const fill = element("span", `fill ${FIELD_CLASS[i]}`);
        track.append(fill);
        td.append(num, document.createTextNode(" "), track);
        tr.append(td);
        cellsOfRow.push({ num, fill, last: NaN });
      });
      const holds = element("td", "holds");
      tr.append(holds);
      bars.push(cellsOfRow);
      goalRows.push({ tr, holds, state: "", suspended: false });
      tbody.append(tr);
    }
    $("goals-note").textContent = (meta.has_goal_values
      ? `Bars from 0 to ${barScale.toFixed(2)}. Priority is eq. (1); the top-level goal of highest priority that requests a sub-space wins it and passes it down to one leaf.`
      : "This trace was saved without the goals' indices: only the winners are shown.") +
      " Orange: the goals holding the motor; blue outline: the gripper.";

    // Commitment suspends Transport in the motor sub-space (SPEC 3.4).
    const suspendedGoal = meta.goal_ids.indexOf("transport");

    function pathOf(leaf, top) {
      const path = new Set();
      for (let g = leaf; g >= 0; g = meta.goal_parents[g]) path.add(g);
      if (top >= 0) path.add(top);
      return path;
    }

    function drawGoals(t) {
      const motorGoal = A.motor_goal[t], motorLeaf = A.motor_leaf[t];
      const gripperGoal = A.gripper_goal[t], gripperLeaf = A.gripper_leaf[t];
      const motorPath = pathOf(motorLeaf, motorGoal), gripperPath = pathOf(gripperLeaf, gripperGoal);
      const suspended = A.suspended[t] > 0;
      for (let g = 0; g < goals; g++) {
        if (meta.has_goal_values) {
          for (let i = 0; i < 4; i++) {
            const value = A[FIELDS[i]][g * steps + t];
            const bar = bars[g][i];
            if (value !== bar.last) {
              bar.last = value;
              bar.num.textContent = value.toFixed(3);
              bar.fill.style.width = `${Math.max(0, Math.min(100, (100 * value) / barScale))}%`;
            }
          }
        }
        const inMotor = motorPath.has(g), inGripper = gripperPath.has(g);
        let state = "";
        if (g === motorGoal) state += "motor-goal ";
        if (g === motorLeaf) state += "motor-leaf ";
        if (g === gripperGoal) state += "gripper-goal ";
        if (g === gripperLeaf) state += "gripper-leaf ";
        const row = goalRows[g];
        if (state !== row.state) {
          row.state = state;
          row.tr.classList.toggle("motor-goal", g === motorGoal);
          row.tr.classList.toggle("motor-leaf", g === motorLeaf);
          row.tr.dataset.holds = state.trim();
          row.holds.textContent = "";
          row.suspended = false;
          if (g === motorGoal || g === motorLeaf) row.holds.append(element("span", "badge motor", g === motorLeaf && g !== motorGoal ? "motor leaf" : "motor"));
          if (g === gripperGoal || g === gripperLeaf) row.holds.append(element("span", "badge gripper", g === gripperLeaf && g !== gripperGoal ? "gripper leaf" : "gripper"));
        }
        const isSuspended = suspended && g === suspendedGoal;
        if (isSuspended !== row.suspended) {
          row.suspended = isSuspended;
          if (isSuspended) row.holds.append(element("span", "badge suspended", "suspended"));
          else row.holds.querySelectorAll(".suspended").forEach((n) => n.remove());
        }
        row.tr.classList.toggle("motor-path", inMotor);
        row.tr.classList.toggle("suspended", suspended && g === suspendedGoal);
        row.tr.classList.toggle("gripper-path", inGripper);
      }
      root.dataset.suspended = suspended ? "true" : "false";
    }

    // ---- status and energy ------------------------------------------------------------
    const EVENTS = [
      ["picked", "picked the item"], ["delivered", "delivered the item"],
      ["collisions_mobj", "collision with a moving object"], ["collisions_sobj", "bump into a static object or the border"],
      ["touched_plus", "collected an Obj+"], ["touched_minus", "entered an Obj-"],
      ["recharge", "docked at C"], ["charged", "charged"],
    ];
    const status = $("status");
    const energyBar = $("energy-bar"), energyValue = $("energy-value");
    // A level's share of its capacity, and the colour of its bar: green, orange, red.
    const share = (level, capacity) => Math.max(0, Math.min(1, level / capacity));
    const barColour = (fraction) => fraction > 0.5 ? "#3cb44b" : fraction > 0.25 ? "#f0a014" : "#e63c3c";
    // The needs beside energy (world.needs), one bar each under the energy's: the level
    // of need n at step t is need_levels[n.level_row * steps + t].
    const extraNeeds = meta.needs.slice(1);
    const needLevel = (need, t) => A.need_levels[need.level_row * steps + t];
    const needBars = extraNeeds.map((need) => {
      const row = element("div", "need");
      row.dataset.need = need.name;
      const label = element("span", "label");
      const swatch = element("span", "swatch");
      swatch.style.background = rgb(need.rgb);
      swatch.title = `its station, ${need.station}`;
      label.append(swatch, document.createTextNode(`${need.name} (${need.station})`));
      const track = element("span", "track");
      const fill = element("span", "fill");
      track.append(fill);
      const value = element("span", "value");
      row.append(label, track, value);
      $("needs").append(row);
      return { need, fill, value };
    });
    function motorName(a) { return meta.motor_names.length ? meta.motor_names[a] : `motor ${a}`; }
    function drawStatus(t) {
      const r = A.position[t], c = A.position[steps + t];
      const happened = [];
      for (const [key, label] of EVENTS) {
        const v = A[key][t];
        if (v > 0) happened.push(key === "charged" ? `charged +${v}` : v > 1 ? `${label} (${v})` : label);
      }
      if (A.switched[t]) happened.unshift("switch to Power Monitor");
      const motor = A.action[t], gripper = A.action[steps + t];
      status.textContent =
        `robot at (${r}, ${c}), aims at (${A.intended[t]}, ${A.intended[steps + t]}); ` +
        `action ${motorName(motor)} + ${gripperNames[gripper] || gripper}; ` +
        `item: ${A.carrying[t] ? "carried" : "not carried"}\n` +
        `motor: ${goalName(A.motor_goal[t])} / ${goalName(A.motor_leaf[t])}; ` +
        `gripper: ${goalName(A.gripper_goal[t])} / ${goalName(A.gripper_leaf[t])}` +
        (A.suspended[t] ? "; Transport suspended (commitment)" : "") + "\n" +
        `this step: ${happened.length ? happened.join(", ") : "nothing happened"}`;
      const energy = A.energy[t];
      const fraction = share(energy, meta.max_energy);
      energyBar.style.width = `${100 * fraction}%`;
      energyBar.style.background = barColour(fraction);
      energyValue.textContent = `${energy} of ${meta.max_energy}${meta.max_energy_known ? "" : " (the highest in the trace)"}, before the action`;
      const levels = [];
      for (const { need, fill, value } of needBars) {
        const level = needLevel(need, t);
        const part = share(level, need.capacity);
        fill.style.width = `${100 * part}%`;
        fill.style.background = barColour(part);
        value.textContent = `${level} of ${need.capacity}`;
        levels.push(`${need.name}=${level}`);
      }
      root.dataset.needs = levels.join(",");
    }

    // ---- the timeline ------------------------------------------------------------
    const timeline = $("timeline");
    const tctx = timeline.getContext("2d");
    const tlBackground = document.createElement("canvas");
    const labelWidth = 150, rowHeight = 14, gap = 3;
    const dockingRow = (t) => A.charged[t] > 0;
    const ROWS = [
      { label: "motor held by", kind: "holder" },
      { label: "energy", kind: "level", height: 36, level: (t) => A.energy[t], capacity: meta.max_energy, colour: "#3cb44b" },
      ...extraNeeds.map((need) => ({
        label: `${need.name} (${need.station})`, kind: "level", height: 24,
        level: (t) => needLevel(need, t), capacity: need.capacity, colour: rgb(need.rgb),
      })),
      { label: "Transport suspended", key: "suspended", colour: [150, 150, 150] },
      { label: "switches", key: "switched", colour: [142, 68, 173] },
      { label: "deliveries", key: "delivered", colour: [47, 125, 225] },
      { label: "picks at A", key: "picked", colour: [230, 170, 0] },
      { label: "MObj collisions", key: "collisions_mobj", colour: [230, 40, 40] },
      { label: "SObj / border bumps", key: "collisions_sobj", colour: [70, 70, 80] },
      { label: "docked at C (charging)", test: dockingRow, colour: [200, 160, 230], ticks: "recharge", tickColour: [120, 50, 170] },
      { label: "Obj+ collected", key: "touched_plus", colour: [60, 180, 75] },
      { label: "Obj- entered", key: "touched_minus", colour: [200, 60, 60] },
    ];
    let tlWidth = 0, tlHeight = 0;
    const plotLeft = labelWidth, plotRight = () => tlWidth - 8;
    // Step t covers [xOf(t), xOf(t + 1)).
    const xOf = (t) => plotLeft + (t / steps) * (plotRight() - plotLeft);
    // Runs of steps at which test holds, one rectangle each.
    function fillRuns(b, test, y, h) {
      let runStart = -1;
      for (let t = 0; t <= steps; t++) {
        const on = t < steps && test(t);
        if (on && runStart < 0) runStart = t;
        if (!on && runStart >= 0) {
          b.fillRect(xOf(runStart), y, Math.max(1, xOf(t) - xOf(runStart)), h);
          runStart = -1;
        }
      }
    }

    function drawTimelineBackground() {
      tlWidth = Math.max(400, timeline.parentElement.clientWidth);
      tlHeight = 6 + ROWS.reduce((sum, row) => sum + (row.height || rowHeight) + gap, 0) + 14;
      timeline.width = Math.round(tlWidth * dpr);
      timeline.height = Math.round(tlHeight * dpr);
      timeline.style.height = `${tlHeight}px`;
      timeline.dataset.plotLeft = String(plotLeft);
      timeline.dataset.plotRight = String(plotRight());
      tlBackground.width = timeline.width;
      tlBackground.height = timeline.height;
      const b = tlBackground.getContext("2d");
      b.setTransform(dpr, 0, 0, dpr, 0, 0);
      b.fillStyle = "#fff";
      b.fillRect(0, 0, tlWidth, tlHeight);
      b.font = "11px system-ui, sans-serif";
      b.textBaseline = "middle";
      let y = 6;
      for (const row of ROWS) {
        const h = row.height || rowHeight;
        b.fillStyle = "#f3f3ee";
        b.fillRect(plotLeft, y, plotRight() - plotLeft, h);
        b.fillStyle = "#444";
        b.textAlign = "right";
        b.fillText(row.label, plotLeft - 6, y + h / 2);
        if (row.kind === "holder") {
          // Runs of one holder as one rectangle each.
          let runStart = 0;
          for (let t = 1; t <= steps; t++) {
            if (t === steps || A.motor_goal[t] !== A.motor_goal[runStart]) {
              const g = A.motor_goal[runStart];
              if (g >= 0) {
                b.fillStyle = rgb(goalColour[g]);
                b.fillRect(xOf(runStart), y, Math.max(1, xOf(t) - xOf(runStart)), h);
              }
              runStart = t;
            }
          }
        } else if (row.kind === "level") {
          // A need's level over the session, from 0 to its capacity.
          b.strokeStyle = row.colour;
          b.lineWidth = 1;
          b.beginPath();
          for (let t = 0; t < steps; t++) {
            const yy = y + h - share(row.level(t), row.capacity) * h;
            if (t === 0) b.moveTo(xOf(t), yy);
            b.lineTo(xOf(t + 1), yy);
          }
          b.stroke();
          b.fillStyle = "#888";
          b.textAlign = "left";
          b.font = "9px system-ui, sans-serif";
          b.fillText(String(row.capacity), plotLeft + 2, y + 5);
          b.fillText("0", plotLeft + 2, y + h - 4);
          b.font = "11px system-ui, sans-serif";
        } else {
          const test = row.test || ((t) => A[row.key][t] > 0);
          b.fillStyle = rgb(row.colour);
          fillRuns(b, test, y, h);
          if (row.ticks) {
            b.fillStyle = rgb(row.tickColour);
            for (let t = 0; t < steps; t++) if (A[row.ticks][t] > 0) b.fillRect(xOf(t), y, 2, h);
          }
        }
        y += h + gap;
      }
      // Step ticks along the bottom.
      b.fillStyle = "#888";
      b.textAlign = "center";
      const every = niceStep(steps / 10);
      for (let t = 0; t < steps; t += every) {
        const mid = (xOf(t) + xOf(t + 1)) / 2;
        b.fillRect(mid, y - gap, 1, 4);
        b.fillText(String(t), mid, y + 6);
      }
      b.textAlign = "right";
      b.fillText("step", plotLeft - 6, y + 6);
    }
    const timelineLegend = $("timeline-legend");
    for (const g of tops) {
      const item = element("span");
      const swatch = element("span", "swatch");
      swatch.style.background = rgb(goalColour[g]);
      item.append(swatch, document.createTextNode(`${meta.goal_names[g]} holds the motor`));
      timelineLegend.append(item);
    }
    function niceStep(raw) {
      const base = Math.pow(10, Math.floor(Math.log10(Math.max(1, raw))));
      for (const m of [1, 2, 5, 10]) if (m * base >= raw) return m * base;
      return 10 * base;
    }
    function drawTimeline(t) {
      tctx.setTransform(1, 0, 0, 1, 0, 0);
      tctx.drawImage(tlBackground, 0, 0);
      tctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      tctx.fillStyle = "rgba(0,0,0,0.75)";
      tctx.fillRect((xOf(t) + xOf(t + 1)) / 2 - 1, 2, 2, tlHeight - 16);
    }

    // ---- state, controls ------------------------------------------------------------
    let step = 0, playing = false, speed = 10, carry = 0, lastTime = 0;
    const scrubber = $("scrubber"), readout = $("step-readout");
    scrubber.max = String(steps - 1);

    function setStep(t) {
      step = Math.max(0, Math.min(steps - 1, t | 0));
      scrubber.value = String(step);
      readout.textContent = `step ${step} of ${steps - 1}`;
      drawGrid(step);
      drawGoals(step);
      drawStatus(step);
      drawTimeline(step);
      const d = root.dataset;
      d.step = String(step);
      d.robot = `${A.position[step]},${A.position[steps + step]}`;
      d.energy = String(A.energy[step]);
      d.carrying = A.carrying[step] ? "true" : "false";
      d.motorGoal = goalId(A.motor_goal[step]);
      d.motorLeaf = goalId(A.motor_leaf[step]);
      d.gripperGoal = goalId(A.gripper_goal[step]);
      d.gripperLeaf = goalId(A.gripper_leaf[step]);
    }

    function frame(now) {
      if (!playing) return;
      carry += ((now - lastTime) / 1000) * speed;
      lastTime = now;
      const advance = Math.floor(carry);
      if (advance > 0) {
        carry -= advance;
        setStep(step + advance);
        if (step >= steps - 1) { pause(); return; }
      }
      requestAnimationFrame(frame);
    }
    function play() {
      if (playing) return;
      if (step >= steps - 1) setStep(0);
      playing = true;
      carry = 0;
      lastTime = performance.now();
      root.dataset.playing = "true";
      $("play").setAttribute("aria-pressed", "true");
      requestAnimationFrame(frame);
    }
    function pause() {
      playing = false;
      root.dataset.playing = "false";
      $("play").setAttribute("aria-pressed", "false");
    }

    const JUMPS = {
      collision: stepsWhere(steps, (t) => A.collisions_mobj[t] > 0 || A.collisions_sobj[t] > 0),
      switch: stepsWhere(steps, (t) => A.switched[t] > 0),
      delivery: stepsWhere(steps, (t) => A.delivered[t] > 0),
      docking: stepsWhere(steps, (t) => A.recharge[t] > 0),
    };
    const note = $("jump-note");
    function jump(kind, forward) {
      pause();
      const list = JUMPS[kind];
      const target = forward ? nextAfter(list, step) : previousBefore(list, step);
      if (target < 0) {
        note.textContent = `no ${forward ? "later" : "earlier"} ${kind} (${list.length} in all)`;
        return;
      }
      const index = nextAfter(list, target - 1);
      note.textContent = `${kind} ${index + 1} of ${list.length}`;
      setStep(target);
    }
    for (const kind of Object.keys(JUMPS)) {
      $(`next-${kind}`).addEventListener("click", () => jump(kind, true));
      $(`prev-${kind}`).addEventListener("click", () => jump(kind, false));
      $(`next-${kind}`).title = `next ${kind} (${JUMPS[kind].length} in the session)`;
      $(`prev-${kind}`).title = `previous ${kind}`;
    }
    $("play").addEventListener("click", play);
    $("pause").addEventListener("click", pause);
    $("step-forward").addEventListener("click", (e) => { pause(); setStep(step + (e.shiftKey ? 10 : 1)); });
    $("step-back").addEventListener("click", (e) => { pause(); setStep(step - (e.shiftKey ? 10 : 1)); });
    $("speed").addEventListener("change", (e) => { speed = Number(e.target.value); });
    scrubber.addEventListener("input", () => { pause(); setStep(Number(scrubber.value)); });

    let dragging = false;
    const seekFromPointer = (e) => {
      const rect = timeline.getBoundingClientRect();
      const fraction = (e.clientX - rect.left - plotLeft) / (plotRight() - plotLeft);
      setStep(Math.floor(Math.max(0, Math.min(1, fraction)) * steps));
    };
    timeline.addEventListener("pointerdown", (e) => { pause(); dragging = true; timeline.setPointerCapture(e.pointerId); seekFromPointer(e); });
    const hover = $("timeline-hover");
    const EVENT_NAMES = [["switched", "switch"], ["delivered", "delivery"], ["picked", "pick"],
      ["collisions_mobj", "MObj collision"], ["collisions_sobj", "bump"], ["recharge", "docking"],
      ["touched_plus", "Obj+"], ["touched_minus", "Obj-"]];
    timeline.addEventListener("pointermove", (e) => {
      if (dragging) seekFromPointer(e);
      const rect = timeline.getBoundingClientRect();
      const fraction = (e.clientX - rect.left - plotLeft) / (plotRight() - plotLeft);
      if (fraction < 0 || fraction > 1) { hover.textContent = ""; return; }
      const t = Math.min(steps - 1, Math.floor(fraction * steps));
      const names = EVENT_NAMES.filter(([key]) => A[key][t] > 0).map(([, label]) => label);
      hover.textContent = `step ${t}: ${goalName(A.motor_goal[t])} holds the motor, energy ${A.energy[t]}` +
        extraNeeds.map((need) => `, ${need.name} ${needLevel(need, t)}`).join("") +
        (names.length ? `; ${names.join(", ")}` : "");
    });
    timeline.addEventListener("pointerleave", () => { hover.textContent = ""; });
    timeline.addEventListener("pointerup", () => { dragging = false; });

    document.addEventListener("keydown", (e) => {
      // The scrubber's own keys would move it by one: the viewer's keys win there too.
      if (e.target instanceof HTMLSelectElement) return;
      if (e.target instanceof HTMLInputElement && e.target.type !== "range") return;
      const keys = { c: "collision", s: "switch", d: "delivery", k: "docking" };
      if (e.key === " ") { e.preventDefault(); if (playing) pause(); else play(); }
      else if (e.key === "ArrowRight") { pause(); setStep(step + (e.shiftKey ? 10 : 1)); e.preventDefault(); }
      else if (e.key === "ArrowLeft") { pause(); setStep(step - (e.shiftKey ? 10 : 1)); e.preventDefault(); }
      else if (e.key === "Home") { pause(); setStep(0); e.preventDefault(); }
      else if (e.key === "End") { pause(); setStep(steps - 1); e.preventDefault(); }
      else if (keys[e.key.toLowerCase()] && !e.ctrlKey && !e.metaKey && !e.altKey) jump(keys[e.key.toLowerCase()], !e.shiftKey);
    });

    let resizeTimer = 0;
    window.addEventListener("resize", () => {
      clearTimeout(resizeTimer);
      resizeTimer = setTimeout(() => { drawTimelineBackground(); drawTimeline(step); }, 100);
    });

    drawTimelineBackground();
    const fromHash = /^#step=(\d+)$/.exec(location.hash);
    setStep(fromHash ? Number(fromHash[1]) : 0);
    root.dataset.steps = String(steps);
    root.dataset.ready = "true";
  }

  async function main() {
    try {
      const payload = JSON.parse($("trace-data").textContent);
      const started = performance.now();
      const arrays = await decode(payload);
      start(payload.meta, arrays);
      root.dataset.loadMs = String(Math.round(performance.now() - started));
    } catch (error) {
      const box = $("error");
      box.hidden = false;
      box.textContent = `The replay could not start: ${error.message}`;
      root.dataset.ready = "error";
      console.error(error);
    }
  }
  main();
})();
