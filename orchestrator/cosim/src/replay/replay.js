// The replay page of a fopid run (docs/replay.md): plays the embedded run on a time slider.
// No network, no library: canvas 2D only. window.replay is the page's state for tests.
(function () {
  'use strict';
  const started = performance.now();
  const D = JSON.parse(document.getElementById('replay-data').textContent);
  const R = D.rows, T = R.time, N = T.length;
  const T0 = T[0], T1 = T[N - 1];
  const PLANS = D.plans || [], SCANS = D.scans, MAP = D.map, MOVERS = D.movers || [];
  const FIRST = D.contacts && D.contacts.first;
  const COLORS = {
    wall: '#444', obstacle: '#a06e3d', mover: '#d62728', robot: 'rgba(31,119,180,0.75)',
    goal: 'rgba(44,160,44,0.35)', plan: '#9467bd', oldPlan: 'rgba(148,103,189,0.3)',
    trail: '#1f77b4', ray: 'rgba(255,127,14,0.45)', hit: '#ff7f0e', map: 'rgba(60,60,60,0.6)',
    contact: '#d62728', replan: '#9467bd',
  };
  const SERIES = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728'];
  const layers = { trail: true, scan: true, map: true, plans: true, movers: true };
  let t = T0, playing = false, speed = 4, lastFrame = null;

  // The last index i of the ascending `a` with a[i] <= x (−1 when none).
  function floorIndex(a, x) {
    let lo = 0, hi = a.length - 1, best = -1;
    while (lo <= hi) {
      const mid = (lo + hi) >> 1;
      if (a[mid] <= x) { best = mid; lo = mid + 1; } else { hi = mid - 1; }
    }
    return best;
  }
  // Linear interpolation of column c between the rows about time s (exact at a row).
  function at(c, i, s) {
    if (i < 0) return c[0];
    if (i >= N - 1 || T[i] === s) return c[i];
    const f = (s - T[i]) / (T[i + 1] - T[i]);
    return c[i] + f * (c[i + 1] - c[i]);
  }
  const planTimes = PLANS.map(p => p.time);
  const scanTimes = SCANS ? SCANS.time : [];
  const EPS = 1e-9;

  function state() {
    const i = Math.max(0, floorIndex(T, t + EPS));
    const exact = Math.abs(T[i] - t) <= EPS;
    const s = exact ? T[i] : t;
    const k = floorIndex(planTimes, t + EPS);
    const j = floorIndex(scanTimes, t + EPS);
    let cells = 0;
    if (MAP) for (const c of MAP.cells) if (cellShown(c)) cells++;
    return {
      t: t, row_time: T[i], row_index: i, exact_row: exact,
      x: at(R.x, i, s), y: at(R.y, i, s), theta: at(R.theta, i, s),
      plan_index: k, plan_time: k >= 0 ? PLANS[k].time : null,
      plan_reason: k >= 0 ? PLANS[k].reason : null, plans: PLANS.length,
      replans: Math.max(0, k), scan_index: j, scan_time: j >= 0 ? scanTimes[j] : null,
      map_cells: cells,
      movers: MOVERS.map(m => ({ name: m.name, x: at(m.x, i, s), y: at(m.y, i, s) })),
      contact: !!(FIRST && FIRST.time <= t + EPS), playing: playing, speed: speed,
    };
  }
  function cellShown(c) {
    return c[2] === null ? t >= T1 - EPS : c[2] <= t + EPS;
  }

  // ---- the world view ----
  const canvas = document.getElementById('world');
  const ctx = canvas.getContext('2d');
  let view = null;
  function bounds() {
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    const add = (x, y, r) => {
      r = r || 0;
      x0 = Math.min(x0, x - r); x1 = Math.max(x1, x + r);
      y0 = Math.min(y0, y - r); y1 = Math.max(y1, y + r);
    };
    if (D.arena) {
      const a = D.arena, w = a.wall_thickness || 0;
      add(a.x_min - w, a.y_min - w); add(a.x_max + w, a.y_max + w);
    } else {
      for (let i = 0; i < N; i++) add(R.x[i], R.y[i], 0.5);
      for (const o of D.obstacles) add(o.centre[0], o.centre[1], 0.5);
      if (D.goal) add(D.goal.at[0], D.goal.at[1], 0.5);
      for (const p of PLANS) for (const q of p.points) add(q[0], q[1]);
    }
    return [x0, y0, x1, y1];
  }
  const BOUNDS = bounds();
  function resize() {
    const dpr = window.devicePixelRatio || 1;
    const w = canvas.clientWidth, h = canvas.clientHeight;
    canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr);
    const [x0, y0, x1, y1] = BOUNDS, pad = 16;
    const scale = Math.min((w - 2 * pad) / (x1 - x0 || 1), (h - 2 * pad) / (y1 - y0 || 1));
    const ox = (w - scale * (x1 - x0)) / 2 - scale * x0;
    const oy = (h + scale * (y1 - y0)) / 2 + scale * y0;
    view = { dpr: dpr, scale: scale, ox: ox, oy: oy, w: w, h: h };
    for (const p of plots) p.resize();
    draw();
  }
  const px = x => view.ox + view.scale * x;
  const py = y => view.oy - view.scale * y;
  function poly(points, close) {
    ctx.beginPath();
    points.forEach((p, n) => (n ? ctx.lineTo(px(p[0]), py(p[1])) : ctx.moveTo(px(p[0]), py(p[1]))));
    if (close) ctx.closePath();
  }
  function boxCorners(c, he, angle) {
    const s = Math.sin(angle), k = Math.cos(angle);
    return [[-1, -1], [1, -1], [1, 1], [-1, 1]].map(([a, b]) =>
      [c[0] + k * a * he[0] - s * b * he[1], c[1] + s * a * he[0] + k * b * he[1]]);
  }
  function drawObstacle(o, centre) {
    const moving = o.moving;
    ctx.fillStyle = moving ? COLORS.mover : COLORS.obstacle;
    if (o.shape === 'circle') {
      ctx.beginPath();
      ctx.arc(px(centre[0]), py(centre[1]), view.scale * o.radius, 0, 2 * Math.PI);
    } else if (o.shape === 'box') {
      poly(boxCorners(centre, o.half_extents, o.angle || 0), true);
    } else {
      const dx = centre[0] - o.centre[0], dy = centre[1] - o.centre[1];
      poly(o.vertices.map(v => [v[0] + dx, v[1] + dy]), true);
    }
    ctx.fill();
  }
  function drawRobot(x, y, theta) {
    const c = D.chassis;
    ctx.fillStyle = COLORS.robot; ctx.strokeStyle = '#0b3c61'; ctx.lineWidth = 1.5;
    let reach;
    if (c.kind === 'box') {
      poly(boxCorners([x, y], [c.half_length, c.half_width], theta), true);
      reach = c.half_length;
    } else {
      ctx.beginPath();
      ctx.arc(px(x), py(y), view.scale * c.radius, 0, 2 * Math.PI);
      reach = c.radius;
    }
    ctx.fill(); ctx.stroke();
    ctx.beginPath(); ctx.strokeStyle = '#fff'; ctx.lineWidth = 2;
    ctx.moveTo(px(x), py(y));
    ctx.lineTo(px(x + reach * Math.cos(theta)), py(y + reach * Math.sin(theta)));
    ctx.stroke();
  }
  function mark(x, y, color, size, cross) {
    ctx.strokeStyle = color; ctx.fillStyle = color; ctx.lineWidth = 2;
    const X = px(x), Y = py(y);
    ctx.beginPath();
    if (cross) {
      ctx.moveTo(X - size, Y - size); ctx.lineTo(X + size, Y + size);
      ctx.moveTo(X - size, Y + size); ctx.lineTo(X + size, Y - size); ctx.stroke();
    } else {
      ctx.moveTo(X, Y - size); ctx.lineTo(X + size, Y); ctx.lineTo(X, Y + size);
      ctx.lineTo(X - size, Y); ctx.closePath(); ctx.fill();
    }
  }
  function poseAt(s) {
    const i = Math.max(0, floorIndex(T, s + EPS));
    return [at(R.x, i, s), at(R.y, i, s), at(R.theta, i, s)];
  }
  function draw() {
    if (!view) return;
    const st = state();
    ctx.setTransform(view.dpr, 0, 0, view.dpr, 0, 0);
    ctx.clearRect(0, 0, view.w, view.h);
    if (D.arena) {
      const a = D.arena, w = a.wall_thickness || 0;
      ctx.fillStyle = COLORS.wall;
      for (const [p, q] of [
        [[a.x_min - w, a.y_min - w], [a.x_max + w, a.y_min]],
        [[a.x_min - w, a.y_max], [a.x_max + w, a.y_max + w]],
        [[a.x_min - w, a.y_min - w], [a.x_min, a.y_max + w]],
        [[a.x_max, a.y_min - w], [a.x_max + w, a.y_max + w]]]) {
        ctx.fillRect(px(p[0]), py(q[1]), view.scale * (q[0] - p[0]), view.scale * (q[1] - p[1]));
      }
    }
    if (layers.map && MAP) {
      const r = MAP.resolution;
      ctx.fillStyle = COLORS.map;
      for (const c of MAP.cells) {
        if (!cellShown(c)) continue;
        ctx.fillRect(px(c[0] - r / 2), py(c[1] + r / 2), view.scale * r, view.scale * r);
      }
    }
    if (D.goal) {
      ctx.fillStyle = COLORS.goal; ctx.beginPath();
      ctx.arc(px(D.goal.at[0]), py(D.goal.at[1]), Math.max(4, view.scale * D.goal.tolerance), 0, 2 * Math.PI);
      ctx.fill();
    }
    D.obstacles.forEach((o, n) => {
      let centre = o.centre;
      const m = MOVERS.find(m => m.index === n);
      if (m) {
        if (!layers.movers) return;
        const sm = st.movers[MOVERS.indexOf(m)];
        centre = [sm.x, sm.y];
      }
      drawObstacle(o, centre);
    });
    if (layers.plans) {
      ctx.setLineDash([6, 4]); ctx.lineWidth = 1.5;
      for (let k = 0; k < st.plan_index; k++) {
        ctx.strokeStyle = COLORS.oldPlan; poly(PLANS[k].points); ctx.stroke();
      }
      ctx.setLineDash([]);
      if (st.plan_index >= 0) {
        ctx.strokeStyle = COLORS.plan; ctx.lineWidth = 2.5;
        poly(PLANS[st.plan_index].points); ctx.stroke();
      }
      for (let k = 1; k <= st.plan_index; k++) {
        const p = poseAt(PLANS[k].time);
        mark(p[0], p[1], COLORS.replan, 6, false);
      }
    }
    if (layers.trail) {
      ctx.strokeStyle = COLORS.trail; ctx.lineWidth = 1.5; ctx.beginPath();
      ctx.moveTo(px(R.x[0]), py(R.y[0]));
      for (let i = 1; i <= st.row_index; i++) ctx.lineTo(px(R.x[i]), py(R.y[i]));
      ctx.lineTo(px(st.x), py(st.y));
      ctx.stroke();
    }
    if (layers.scan && SCANS && st.scan_index >= 0) {
      const [sx, sy, sth] = SCANS.pose[st.scan_index];
      const ranges = SCANS.ranges[st.scan_index];
      ctx.lineWidth = 1;
      SCANS.angles.forEach((a, n) => {
        const d = ranges[n], ex = sx + d * Math.cos(sth + a), ey = sy + d * Math.sin(sth + a);
        ctx.strokeStyle = COLORS.ray; ctx.beginPath();
        ctx.moveTo(px(sx), py(sy)); ctx.lineTo(px(ex), py(ey)); ctx.stroke();
        if (d < SCANS.max_range - 1e-6) {
          ctx.fillStyle = COLORS.hit; ctx.fillRect(px(ex) - 2, py(ey) - 2, 4, 4);
        }
      });
    }
    drawRobot(st.x, st.y, st.theta);
    if (st.contact) {
      const p = poseAt(FIRST.time);
      mark(p[0], p[1], COLORS.contact, 8, true);
    }
    showReadout(st);
    for (const p of plots) p.cursor();
  }

  // ---- time plots ----
  const plots = [];
  function Plot(spec) {
    const div = document.createElement('div');
    div.className = 'plot';
    const names = spec.series.map((s, n) =>
      `<span style="color:${SERIES[n % SERIES.length]}">${s}</span>`).join(', ');
    div.innerHTML = `<h3>${spec.title} <small>${spec.unit ? '[' + spec.unit + '] ' : ''}${names}</small></h3>`;
    const wrap = document.createElement('div');
    wrap.className = 'wrap';
    const cv = document.createElement('canvas'), over = document.createElement('canvas');
    wrap.appendChild(cv); wrap.appendChild(over); div.appendChild(wrap);
    document.getElementById('plots').appendChild(div);
    const c = cv.getContext('2d'), o = over.getContext('2d');
    const data = spec.series.map(s => D.signals[s]);
    let lo = Infinity, hi = -Infinity;
    for (const d of data) for (const v of d) if (v !== null) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (!(hi > lo)) { lo -= 1; hi += 1; }
    const padY = 0.05 * (hi - lo);
    lo -= padY; hi += padY;
    const L = 46, B = 16;
    let ready = false, W = 0, H = 0;  // CSS pixels, read once per resize (a read can lay out)
    const X = s => L + (W - L - 4) * (s - T0) / (T1 - T0 || 1);
    const Y = v => 4 + (H - B - 4) * (hi - v) / (hi - lo);
    // One series as a line through, per pixel column, its first, lowest, highest and last
    // value there: the same picture as every row at the screen's resolution.
    function series(d) {
      let col = null, first, min, max, last, pen = false;
      const flush = () => {
        if (col === null) return;
        const pts = [first, min, max, last];
        for (const v of pts) {
          if (pen) c.lineTo(col, Y(v)); else c.moveTo(col, Y(v));
          pen = true;
        }
      };
      c.beginPath();
      for (let i = 0; i < N; i++) {
        const v = d[i];
        if (v === null) { flush(); col = null; pen = false; continue; }
        const x = Math.round(X(T[i]));
        if (x !== col) { flush(); col = x; first = min = max = v; } else { min = Math.min(min, v); max = Math.max(max, v); }
        last = v;
      }
      flush();
      c.stroke();
    }
    this.resize = function () {
      const dpr = window.devicePixelRatio || 1;
      W = cv.clientWidth; H = cv.clientHeight;
      for (const k of [cv, over]) { k.width = Math.round(W * dpr); k.height = Math.round(H * dpr); }
      c.setTransform(dpr, 0, 0, dpr, 0, 0); o.setTransform(dpr, 0, 0, dpr, 0, 0);
      c.clearRect(0, 0, W, H);
      c.fillStyle = '#666'; c.font = '10px system-ui, sans-serif'; c.strokeStyle = '#eee';
      for (const v of [lo + padY, (lo + hi) / 2, hi - padY]) {
        c.beginPath(); c.moveTo(L, Y(v)); c.lineTo(W, Y(v)); c.stroke();
        c.fillText(v.toPrecision(3), 2, Y(v) + 3);
      }
      c.fillText(T0.toFixed(0) + ' s', L, H - 3);
      c.fillText(T1.toFixed(1) + ' s', W - 40, H - 3);
      c.strokeStyle = 'rgba(148,103,189,0.5)';
      for (const p of PLANS.slice(1)) { c.beginPath(); c.moveTo(X(p.time), 4); c.lineTo(X(p.time), H - B); c.stroke(); }
      if (FIRST) { c.strokeStyle = COLORS.contact; c.beginPath(); c.moveTo(X(FIRST.time), 4); c.lineTo(X(FIRST.time), H - B); c.stroke(); }
      c.lineWidth = 1;
      data.forEach((d, n) => { c.strokeStyle = SERIES[n % SERIES.length]; series(d); });
      ready = true;
    };
    this.cursor = function () {
      if (!ready) return;
      o.clearRect(0, 0, W, H);
      o.strokeStyle = '#000'; o.lineWidth = 1; o.beginPath();
      o.moveTo(X(t), 4); o.lineTo(X(t), H - B); o.stroke();
    };
    over.addEventListener('click', e => {
      const r = over.getBoundingClientRect();
      seek(T0 + (e.clientX - r.left - L) / (W - L - 4) * (T1 - T0));
    });
  }

  // ---- controls and text ----
  const slider = document.getElementById('slider');
  const playButton = document.getElementById('play');
  slider.min = T0; slider.max = T1;
  slider.addEventListener('input', () => { seek(parseFloat(slider.value)); });
  playButton.addEventListener('click', () => (playing ? pause() : play()));
  document.getElementById('speed').addEventListener('change', e => setSpeed(parseFloat(e.target.value)));
  document.addEventListener('keydown', e => {
    if (e.code === 'Space' && e.target.tagName !== 'SELECT') { e.preventDefault(); playing ? pause() : play(); }
  });
  const fmt = (v, d) => (v === null || v === undefined ? '—' : Number(v).toFixed(d));
  function showReadout(st) {
    document.getElementById('clock').textContent = `t = ${st.t.toFixed(3)} s / ${T1.toFixed(2)} s`;
    slider.value = st.t;
    const rows = [
      ['x, y', `${fmt(st.x, 3)} m, ${fmt(st.y, 3)} m`], ['θ', `${fmt(st.theta, 3)} rad`],
    ];
    const i = st.row_index;
    for (const [k, u] of [['v', 'm/s'], ['omega', 'rad/s'], ['e_v', 'm/s'], ['e_theta', 'rad'], ['u_r', ''], ['u_l', '']]) {
      if (D.signals[k]) rows.push([k === 'omega' ? 'ω' : k, `${fmt(D.signals[k][i], 4)} ${u}`]);
    }
    if (PLANS.length) {
      rows.push(['plan', st.plan_index >= 0
        ? `${st.plan_index + 1} of ${PLANS.length} (${st.plan_reason}, t = ${fmt(st.plan_time, 3)} s)` : 'none yet']);
    }
    if (SCANS) rows.push(['scan', st.scan_index >= 0 ? `at t = ${fmt(st.scan_time, 3)} s` : '—']);
    if (MAP) rows.push(['map', `${st.map_cells} of ${MAP.cells.length} cells (${MAP.kind})`]);
    if (D.contacts.count !== null) {
      rows.push(['contacts', `${D.contacts.count}` + (FIRST ? ` (first: ${FIRST.obstacle}, t = ${fmt(FIRST.time, 3)} s)` : '')]);
    }
    document.getElementById('readout').innerHTML =
      rows.map(([k, v]) => `<tr><td>${k}</td><td>${v}</td></tr>`).join('');
    document.querySelectorAll('#events li').forEach(li => {
      li.classList.toggle('past', parseFloat(li.dataset.t) <= st.t + EPS);
    });
  }
  function text(id, s) { document.getElementById(id).textContent = s; }
  function setup() {
    text('title', `${D.scenario} — replay`);
    text('description', D.description || '');
    const S = D.summary, bits = [];
    if (S.ise_v !== null) bits.push(`ISE_v = ${Number(S.ise_v).toExponential(3)}, ISE_θ = ${Number(S.ise_theta).toExponential(3)}`);
    if (D.contacts.count !== null) bits.push(`${D.contacts.count} contact(s)`);
    if (S.min_clearance !== null) bits.push(`min clearance ${fmt(S.min_clearance, 3)} m`);
    if (S.goal_reached !== null) bits.push(S.goal_reached ? 'goal reached' : 'goal missed');
    if (S.reason) bits.push(S.reason);
    text('verdict', bits.join(' · '));
    const fs = document.getElementById('layers');
    const have = { trail: true, scan: !!SCANS, map: !!MAP, plans: PLANS.length > 0, movers: MOVERS.length > 0 };
    for (const k of Object.keys(layers)) {
      if (!have[k]) continue;
      const l = document.createElement('label');
      l.innerHTML = `<input type="checkbox" data-layer="${k}" checked> ${k}`;
      l.firstChild.addEventListener('change', e => { layers[k] = e.target.checked; draw(); });
      fs.appendChild(l);
    }
    const legend = [['robot (true footprint)', COLORS.robot], ['trail', COLORS.trail], ['obstacle', COLORS.obstacle]];
    if (MOVERS.length) legend.push(['moving obstacle', COLORS.mover]);
    if (PLANS.length) legend.push(['plan in force', COLORS.plan], ['replan', COLORS.replan]);
    if (SCANS) legend.push(['scan rays', COLORS.hit]);
    if (MAP) legend.push(['mapped cells', COLORS.map]);
    if (D.goal) legend.push(['goal', COLORS.goal]);
    document.getElementById('legend').innerHTML =
      legend.map(([k, c]) => `<span><i style="background:${c}"></i>${k}</span>`).join('');
    const ev = [];
    PLANS.forEach((p, k) => ev.push([p.time, k === 0 ? `first plan (${p.reason})` : `replan ${k} (${p.reason})`]));
    if (FIRST) ev.push([FIRST.time, `first contact: ${FIRST.obstacle}`]);
    ev.sort((a, b) => a[0] - b[0]);
    const ol = document.getElementById('events');
    for (const [s, what] of ev) {
      const li = document.createElement('li');
      li.dataset.t = s; li.textContent = `t = ${s.toFixed(3)} s: ${what}`;
      li.addEventListener('click', () => seek(s));
      ol.appendChild(li);
    }
    const notes = [`${N} of ${D.source_rows} rows of ${D.source} shown (${D.stride === 1 ? 'every row' : 'one row in ' + D.stride + ' and the rows at the events'}); the pose between rows is interpolated.`];
    if (MAP && MAP.kind !== 'known') notes.push('The navigator records only its final map: a cell is drawn from the first recorded scan whose hit falls within one cell of it.');
    if (MOVERS.length) notes.push('Moving obstacles are not in the trajectory: their centres come from the scenario\'s world stepped on the run\'s time grid (a mover\'s motion does not depend on the robot).');
    if (FIRST && D.contacts.count > 1) notes.push('Only the first contact is recorded with its time; the others are counted.');
    text('notes', notes.join(' '));
    for (const spec of D.plots) plots.push(new Plot(spec));
  }

  function seek(s) {
    t = Math.min(T1, Math.max(T0, Number(s)));
    draw();
    return state();
  }
  function play() {
    if (t >= T1) t = T0;
    playing = true; lastFrame = null;
    playButton.textContent = '❚❚ pause';
    requestAnimationFrame(frame);
  }
  function pause() { playing = false; playButton.textContent = '▶ play'; draw(); }
  function setSpeed(s) {
    speed = s;
    const sel = document.getElementById('speed');
    if (parseFloat(sel.value) !== s) sel.value = String(s);
  }
  function frame(now) {
    if (!playing) return;
    if (lastFrame !== null) t = Math.min(T1, t + speed * (now - lastFrame) / 1000);
    lastFrame = now;
    draw();
    if (t >= T1) { pause(); return; }
    requestAnimationFrame(frame);
  }

  setup();
  window.addEventListener('resize', resize);
  resize();
  // timing: ms since the navigation began when this script started and when it was done.
  const timing = { script_start: started, ready: performance.now() };
  window.replay = {
    seek: seek, state: state, play: play, pause: pause, speed: setSpeed, data: D, timing: timing,
    ready: true,
  };
})();
