// The Pursuit web view: polls /api/state, draws the arena to scale on the canvas and fills the
// paper's data area (Environment, Hunter, Runner, Network); sends the Control area's buttons as the
// same pursuit/control samples `pursuit ctl` sends, and confirms them from the world's state. On a
// recording (`pursuit replay`) the Control area gives way to the replay bar (/api/replay).
// window.pursuitDrawn lists what the last draw put on the canvas (for browser tests).
'use strict';

const POLL_MS = 100;
const CHASER_COLOURS = ['#1565c0', '#2e7d32', '#6a1b9a', '#00838f', '#ef6c00', '#4e342e', '#ad1457'];
const ESCAPEE_COLOUR = '#c62828';

const canvas = document.getElementById('arena');
const ctx = canvas.getContext('2d');
let scene = null;
let state = null;
// Every request for a state takes a number when it is sent; a reply is shown only if no later-sent
// request's reply has been shown, so a poll answered after a replay seek cannot draw the old frame.
let stateAsked = 0;
let stateShown = 0;
function fresher(asked) {
  if (asked <= stateShown) return false;
  stateShown = asked;
  return true;
}
let pending = null;  // {command, check(state) -> bool, text}

function $(id) { return document.getElementById(id); }

function fmt(v, digits) { return (v === null || v === undefined) ? '–' : Number(v).toFixed(digits); }

function colour(id) { return id === -1 ? ESCAPEE_COLOUR : CHASER_COLOURS[(id - 1) % CHASER_COLOURS.length]; }

// ---- drawing ----

function layout() {
  const w = scene.arena.width, h = scene.arena.height;
  const margin = 10;
  const s = Math.min((canvas.width - 2 * margin) / w, (canvas.height - 2 * margin) / h);
  const ox = (canvas.width - w * s) / 2, oy = (canvas.height - h * s) / 2;
  // Global frame: x right, y up; the canvas has y down.
  return { s, X: (x) => ox + x * s, Y: (y) => oy + (h - y) * s };
}

function draw() {
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  if (!scene || !scene.joined) {
    ctx.fillStyle = '#666';
    ctx.font = '18px sans-serif';
    ctx.fillText(state ? 'waiting for an experiment on ' + state.source : 'connecting…', 20, 40);
    return;
  }
  const L = layout();
  // Walls.
  ctx.lineWidth = 3;
  ctx.strokeStyle = '#333';
  ctx.strokeRect(L.X(0), L.Y(scene.arena.height), scene.arena.width * L.s, scene.arena.height * L.s);
  // Obstacles (lower-left corner and size).
  ctx.fillStyle = '#8d8d8d';
  for (const o of scene.obstacles) ctx.fillRect(L.X(o.x), L.Y(o.y + o.height), o.width * L.s, o.height * L.s);
  if (!state || !state.robots) return;
  const robots = state.robots;
  const byId = new Map(robots.map((r) => [r.id, r]));
  // Fields and trails stay inside the walls (walls block sight anyway).
  ctx.save();
  ctx.beginPath();
  ctx.rect(L.X(0), L.Y(scene.arena.height), scene.arena.width * L.s, scene.arena.height * L.s);
  ctx.clip();
  if ($('show-fields').checked) {
    for (const r of robots) {
      if (r.x === null || r.y === null || r.heading === null) continue;
      const cx = L.X(r.x), cy = L.Y(r.y), a = -r.heading;  // canvas angles turn clockwise
      ctx.fillStyle = colour(r.id) + '18';
      ctx.strokeStyle = colour(r.id) + '60';
      ctx.lineWidth = 1;
      ctx.beginPath();  // far field: the fan
      ctx.moveTo(cx, cy);
      ctx.arc(cx, cy, scene.far_range * L.s, a - scene.far_half_angle, a + scene.far_half_angle);
      ctx.closePath();
      ctx.fill();
      ctx.stroke();
      ctx.beginPath();  // near field: the circle
      ctx.arc(cx, cy, scene.near_range * L.s, 0, 2 * Math.PI);
      ctx.stroke();
    }
  }
  if ($('show-trails').checked && state.trails) {
    state.trails.forEach((t, i) => {
      if (!robots[i] || t.length < 2) return;
      ctx.strokeStyle = colour(robots[i].id) + '90';
      ctx.lineWidth = 2;
      ctx.beginPath();
      t.forEach((p, k) => { if (k === 0) ctx.moveTo(L.X(p[0]), L.Y(p[1])); else ctx.lineTo(L.X(p[0]), L.Y(p[1])); });
      ctx.stroke();
    });
  }
  // Who sensed whom (amber), and the reports each chaser had at its decision (blue, from the sender).
  if ($('show-sights').checked) {
    ctx.strokeStyle = '#ffb300';
    ctx.lineWidth = 1.5;
    for (const r of robots) {
      for (const id of r.sees || []) {
        const o = byId.get(id);
        if (!o || r.x === null || o.x === null) continue;
        ctx.beginPath(); ctx.moveTo(L.X(r.x), L.Y(r.y)); ctx.lineTo(L.X(o.x), L.Y(o.y)); ctx.stroke();
      }
    }
  }
  if ($('show-reports').checked) {
    ctx.strokeStyle = '#64b5f6';
    ctx.lineWidth = 1.5;
    ctx.setLineDash([4, 3]);
    for (const r of robots) {
      for (const id of r.reports || []) {
        const o = byId.get(id);
        if (!o || r.x === null || o.x === null) continue;
        ctx.beginPath(); ctx.moveTo(L.X(o.x), L.Y(o.y)); ctx.lineTo(L.X(r.x), L.Y(r.y)); ctx.stroke();
      }
    }
    ctx.setLineDash([]);
  }
  // Each chaser's estimate of the escapee (a cross) and its Kalman forecast of a teammate whose
  // report was missing (a square, dashed to where the teammate really is).
  if ($('show-estimates').checked) {
    ctx.lineWidth = 2;
    for (const r of robots) {
      ctx.strokeStyle = colour(r.id);
      if (r.estimate && r.estimate.x !== null) {
        const x = L.X(r.estimate.x), y = L.Y(r.estimate.y);
        ctx.beginPath(); ctx.moveTo(x - 5, y - 5); ctx.lineTo(x + 5, y + 5); ctx.moveTo(x + 5, y - 5); ctx.lineTo(x - 5, y + 5); ctx.stroke();
      }
      if (r.mate && r.mate.forecast && r.mate.x !== null) {
        const x = L.X(r.mate.x), y = L.Y(r.mate.y);
        ctx.strokeRect(x - 5, y - 5, 10, 10);
        const m = byId.get(r.mate.id);
        if (m && m.x !== null) {
          ctx.setLineDash([2, 3]);
          ctx.beginPath(); ctx.moveTo(x, y); ctx.lineTo(L.X(m.x), L.Y(m.y)); ctx.stroke();
          ctx.setLineDash([]);
        }
      }
    }
  }
  ctx.restore();
  if ($('show-captures').checked && state.last_capture && state.last_capture.x !== null) {
    const c = state.last_capture, x = L.X(c.x), y = L.Y(c.y), m = 12;
    ctx.strokeStyle = '#000';
    ctx.lineWidth = 3;
    ctx.beginPath();
    ctx.moveTo(x - m, y - m); ctx.lineTo(x + m, y + m);
    ctx.moveTo(x + m, y - m); ctx.lineTo(x - m, y + m);
    ctx.stroke();
    ctx.fillStyle = '#000';
    ctx.font = '12px sans-serif';
    const label = 'captured in round ' + c.round + ' by ' + c.captor;
    const right = x + m + 2 + ctx.measureText(label).width < canvas.width;
    ctx.textAlign = right ? 'start' : 'end';
    ctx.fillText(label, right ? x + m + 2 : x - m - 2, y - m);
    ctx.textAlign = 'start';
  }
  const drawn = [];
  for (const r of robots) {
    if (r.x === null || r.y === null) continue;
    const cx = L.X(r.x), cy = L.Y(r.y), rad = Math.max(3, scene.robot_radius * L.s);
    drawn.push({ id: r.id, x: r.x, y: r.y, canvasX: cx, canvasY: cy, radius: rad, colour: colour(r.id) });
    ctx.fillStyle = colour(r.id);
    ctx.beginPath();
    ctx.arc(cx, cy, rad, 0, 2 * Math.PI);
    ctx.fill();
    if (r.heading !== null) {  // heading: a line from the centre past the rim
      ctx.strokeStyle = '#000';
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.moveTo(cx, cy);
      ctx.lineTo(cx + Math.cos(r.heading) * rad * 1.8, cy - Math.sin(r.heading) * rad * 1.8);
      ctx.stroke();
    }
    ctx.fillStyle = '#fff';
    ctx.font = 'bold ' + Math.round(Math.max(9, rad)) + 'px sans-serif';
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    ctx.fillText(String(r.id), cx, cy);
    ctx.textAlign = 'start';
    ctx.textBaseline = 'alphabetic';
  }
  window.pursuitDrawn = { round: state.round, cycle: state.cycle, robots: drawn };
}

// ---- data area ----

function rows(list) {
  return list.map((r) => '<tr><td>' + r.id + '</td><td>' + fmt(r.x, 1) + '</td><td>' + fmt(r.y, 1) +
    '</td><td>' + fmt(r.heading === null ? null : r.heading * 180 / Math.PI, 0) + '°</td></tr>').join('');
}

function fill() {
  $('source').textContent = state.source + (state.joined ? '' : ': waiting for an experiment');
  const badge = $('run-state');
  const mode = !state.joined ? 'waiting' : state.replay ? (state.replay.playing ? 'replaying' : 'replay paused')
    : state.finished ? 'finished' : state.paused ? 'paused' : 'running';
  badge.textContent = mode;
  badge.className = 'badge ' + mode.replace(' ', '-');
  // Step means one cycle while paused; the world ignores it otherwise.
  document.querySelector('button[data-command="step"]').disabled = mode !== 'paused';
  $('env-round').textContent = state.round;
  $('env-cycle').textContent = state.cycle;
  $('env-cached').textContent = state.captures === undefined ? '–' : state.captures === null ? 'unknown' : state.captures;
  $('env-sleep').textContent = state.sleep_ms === undefined ? '–' : state.sleep_ms + ' ms';
  $('env-rate').textContent = state.rate === undefined ? '–' : state.rate === null ? 'unknown' : (100 * state.rate).toFixed(1) + ' %';
  $('env-steps').textContent = state.used_steps === undefined ? '–' : state.used_steps;
  $('env-strategy').textContent = state.escapee_strategy || '–';
  $('env-experiment').textContent = state.experiment || '–';
  $('hunter-rows').innerHTML = rows(state.robots.filter((r) => r.id !== -1));
  $('runner-rows').innerHTML = rows(state.robots.filter((r) => r.id === -1));
  if (state.escapee_strategy && document.activeElement !== $('strategy')) $('strategy').value = state.escapee_strategy;
  if (state.sleep_ms !== undefined && document.activeElement !== $('sleep')) $('sleep').value = state.sleep_ms;
  fillNetwork();
  fillReplay();
  if (pending && pending.failed && pending.failed(state)) {
    status(pending.text + ': failed (a chaser could not write its Q-table; its log says why)', true);
    pending = null;
  } else if (pending && pending.check(state)) {
    status(pending.text + ': confirmed by the world', false);
    pending = null;
  }
}

function fillNetwork() {
  const n = state.network;
  if (!n) return;
  $('net-rate').textContent = fmt(n.cycles_per_second, 0);
  $('net-latency').textContent = n.cycles_counted ? (n.last_latency_us / 1000).toFixed(2) + ' ms (mean ' + (n.mean_latency_us / 1000).toFixed(2) + ')' : '–';
  $('net-cycles').textContent = n.cycles_counted;
  const sent = new Map((n.reports_sent || []).map((s) => [s.id, s.sent]));
  $('net-links').innerHTML = (n.links || []).map((l) => '<tr><td>' + l.from + ' → ' + l.to + '</td><td>' +
    (sent.get(l.from) || 0) + '</td><td>' + l.received + '</td><td>' + l.lost + '</td><td>' + l.late + '</td></tr>').join('');
}

// ---- replay ----

let replayRounds = '';
function fillReplay() {
  const r = state.replay;
  $('replay-bar').hidden = !r;
  $('controls').hidden = !!r;
  if (!r) return;
  const scrub = $('replay-scrub');
  scrub.max = Math.max(0, r.frames - 1);
  if (document.activeElement !== scrub) scrub.value = r.frame;
  $('replay-frame').textContent = 'cycle ' + state.cycle + ' (' + (r.frame + 1) + ' / ' + r.frames + ')' + (r.playing ? ' playing' : '');
  const key = r.rounds.map((x) => x.round).join(',');
  if (key !== replayRounds) {
    replayRounds = key;
    $('replay-round').innerHTML = r.rounds.map((x) => '<option value="' + x.round + '">' + x.round +
      (x.evaluation ? ' eval' : '') + (x.captured ? ' captured by ' + x.captor : ' escaped') + ', ' + x.cycles + ' cycles</option>').join('');
  }
  if (document.activeElement !== $('replay-round')) $('replay-round').value = String(r.round);
  if (document.activeElement !== $('replay-speed')) $('replay-speed').value = String(r.speed);
}

async function replay(body) {
  try {
    const asked = ++stateAsked;
    const reply = await post('/api/replay', body);
    if (!fresher(asked)) return;
    state = reply;
    fill();
    draw();
  } catch (e) {
    status('replay: ' + e.message, true);
  }
}
$('replay-play').addEventListener('click', () => replay({ command: 'play' }));
$('replay-pause').addEventListener('click', () => replay({ command: 'pause' }));
$('replay-step').addEventListener('click', () => replay({ command: 'step' }));
$('replay-back').addEventListener('click', () => replay({ command: 'back' }));
$('replay-capture').addEventListener('click', () => replay({ command: 'next_capture' }));
$('replay-scrub').addEventListener('input', () => replay({ command: 'seek', frame: Number($('replay-scrub').value) }));
$('replay-speed').addEventListener('change', () => replay({ command: 'speed', speed: Number($('replay-speed').value) }));
$('replay-round').addEventListener('change', () => replay({ command: 'round', round: Number($('replay-round').value) }));

function status(text, error) {
  const el = $('control-status');
  el.textContent = text;
  el.className = error ? 'error' : '';
}

// ---- controls ----

const CONFIRM = {
  run: (s) => !s.paused,
  resume: (s) => !s.paused,
  pause: (s) => s.paused,
  stop: (s) => s.finished,
};

async function post(path, body) {
  const res = await fetch(path, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
  const reply = await res.json().catch(() => ({}));
  if (!res.ok) throw new Error(reply.error || res.statusText);
  return reply;
}

async function control(body, text, check, failed = null) {
  try {
    await post('/api/control', body);
    pending = check ? { text, check, failed } : null;
    status(text + ': sent' + (check ? ', waiting for the world' : ''), false);
  } catch (e) {
    status(text + ': ' + e.message, true);
  }
}

for (const b of document.querySelectorAll('button[data-command]')) {
  b.addEventListener('click', () => {
    const c = b.dataset.command;
    let check = CONFIRM[c];
    if (c === 'step') {
      const r = state ? state.round : 0, k = state ? state.cycle : 0;
      check = (s) => s.paused && (s.round !== r || s.cycle !== k);
    }
    let failed = null;
    if (c === 'save') {
      const before = state ? state.saves_confirmed : 0, failedBefore = state ? state.saves_failed || 0 : 0;
      check = (s) => s.saves_confirmed > before;
      failed = (s) => (s.saves_failed || 0) > failedBefore;
    }
    control({ command: c }, c, check, failed);
  });
}
$('strategy').addEventListener('change', () => {
  const v = $('strategy').value;
  control({ command: 'strategy', strategy: v }, 'escapee ' + v, (s) => s.escapee_strategy === v);
  $('strategy').blur();
});
$('set-sleep').addEventListener('click', () => {
  const ms = Math.max(0, Math.min(60000, Math.round(Number($('sleep').value) || 0)));
  control({ command: 'sleep', sleep_ms: ms }, 'sleep ' + ms + ' ms', (s) => s.sleep_ms === ms);
});

// Arrow keys steer the escapee when its algorithm is human; held keys are resent while held.
const held = new Set();
const KEYS = { ArrowUp: 'up', ArrowDown: 'down', ArrowLeft: 'left', ArrowRight: 'right' };
function sendKeys() { post('/api/human', { keys: Array.from(held) }).catch(() => {}); }
document.addEventListener('keydown', (e) => {
  if (!KEYS[e.key] || !state || state.escapee_strategy !== 'human') return;
  e.preventDefault();
  if (!held.has(KEYS[e.key])) { held.add(KEYS[e.key]); sendKeys(); }
});
document.addEventListener('keyup', (e) => {
  if (!KEYS[e.key] || !held.has(KEYS[e.key])) return;
  held.delete(KEYS[e.key]);
  sendKeys();
});
setInterval(() => { if (held.size) sendKeys(); }, 100);

for (const id of ['show-fields', 'show-trails', 'show-captures', 'show-sights', 'show-reports', 'show-estimates']) {
  $(id).addEventListener('change', draw);
}

// ---- polling ----

async function poll() {
  try {
    const asked = ++stateAsked;
    const res = await fetch('/api/state', { cache: 'no-store' });
    const reply = await res.json();
    if (fresher(asked)) {
      state = reply;
      if (state.joined && (!scene || scene.experiment !== state.experiment)) {
        scene = await (await fetch('/api/scene', { cache: 'no-store' })).json();
      }
      fill();
      draw();
    }
  } catch (e) {
    $('source').textContent = 'lost the view server: ' + e.message;
  }
  setTimeout(poll, POLL_MS);
}
poll();
