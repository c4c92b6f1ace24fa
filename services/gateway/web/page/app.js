// lds-tracker operator view. Reads the gateway's JSON API (/api/v1, the gRPC methods in JSON)
// and its live feed (/api/v1/events, Server-Sent Events). It thins what it draws: positions are
// taken in as they come (counted), but markers are redrawn at most 5 times a second, the plots
// once a second, and tracks keep one point per 100 ms per target, so the page never falls
// behind a 1 kHz stream (S.busyMs: the time its handlers took).
'use strict';

const DRAW_EVERY_MS = 200;
const PLOTS_EVERY_MS = 1000;
const TRACK_STEP_MS = 100;
const TRACK_POINTS = 300;
const SAMPLES_MAX = 1500;
const REF_MATCH_M = 50;     // an unlabelled position this close to a surveyed point is its sighting
const WGS84_A = 6378137.0, WGS84_E2 = 6.69437999014e-3;

const S = {
  token: sessionStorage.getItem('ldst-token'), mayRun: false, mayActivate: false, tokensRequired: false,
  trackers: {}, poses: {}, refs: {}, targets: {}, runs: [], calibrations: {},
  received: 0, dropped: 0, drawn: 0, refSightings: {}, rangeSamples: [], residuals: null,
  residualRun: null, busyMs: 0, plotsDrawnAt: 0,
};
if (location.hash.startsWith('#token=')) {
  S.token = decodeURIComponent(location.hash.slice(7));
  sessionStorage.setItem('ldst-token', S.token);
}

// ---- the API -----------------------------------------------------------------------------------
async function api(path, options = {}) {
  const headers = Object.assign({'Accept': 'application/json'}, options.headers || {});
  if (S.token) headers['Authorization'] = 'Bearer ' + S.token;
  const response = await fetch(path, Object.assign({}, options, {headers}));
  const body = await response.json().catch(() => ({}));
  if (!response.ok) {
    const error = new Error(`${path}: ${response.status} ${body.code || ''} ${body.message || ''}`);
    error.status = response.status;
    throw error;
  }
  return body;
}
const esc = (s) => String(s).replace(/[&<>"']/g, (c) => `&#${c.charCodeAt(0)};`);
const trackerId = (name) => name.replace(/^trackers\//, '');

// ---- geometry: small offsets on the ellipsoid ---------------------------------------------------
function radii(latDeg) {
  const s = Math.sin(latDeg * Math.PI / 180), w = 1 - WGS84_E2 * s * s;
  return {m: WGS84_A * (1 - WGS84_E2) / Math.pow(w, 1.5), n: WGS84_A / Math.sqrt(w)};
}
/// East/north/up metres of (lat, lon, h) from the origin o.
function enu(o, lat, lon, h) {
  const r = radii(o.lat_deg);
  return {e: (lon - o.lon_deg) * Math.PI / 180 * r.n * Math.cos(o.lat_deg * Math.PI / 180),
          n: (lat - o.lat_deg) * Math.PI / 180 * r.m, u: h - o.height_m};
}
function offset(lat, lon, e, n) {
  const r = radii(lat);
  return [lat + n / r.m * 180 / Math.PI,
          lon + e / (r.n * Math.cos(lat * Math.PI / 180)) * 180 / Math.PI];
}
/// The 1-sigma ellipse of the horizontal ENU covariance, as lat/lon points.
function ellipse(p) {
  const ee = p.cov_ee_m2 || p.sigma_east_m ** 2, nn = p.cov_nn_m2 || p.sigma_north_m ** 2;
  const en = p.cov_en_m2 || 0;
  const mid = (ee + nn) / 2, half = Math.sqrt(((ee - nn) / 2) ** 2 + en * en);
  const a = Math.sqrt(Math.max(mid + half, 0)), b = Math.sqrt(Math.max(mid - half, 0));
  const theta = 0.5 * Math.atan2(2 * en, ee - nn);  // major axis, from east towards north
  const points = [];
  for (let k = 0; k < 36; ++k) {
    const t = k * Math.PI / 18, x = a * Math.cos(t), y = b * Math.sin(t);
    points.push(offset(p.lat_deg, p.lon_deg, x * Math.cos(theta) - y * Math.sin(theta),
                       x * Math.sin(theta) + y * Math.cos(theta)));
  }
  return points;
}

// ---- the map -----------------------------------------------------------------------------------
let map, gridLayer, fittedOnce = false;
function setUpMap(tileUrl) {
  map = L.map('map', {zoomControl: true, attributionControl: false}).setView([0, 0], 2);
  if (tileUrl) L.tileLayer(tileUrl, {maxZoom: 20}).addTo(map);
  L.control.scale({metric: true, imperial: false, maxWidth: 160}).addTo(map);
  gridLayer = L.layerGroup().addTo(map);
  map.on('moveend zoomend resize', drawGrid);
}
/// A metric grid: lines every 1, 2 or 5 x 10^k metres, about eight across the view.
function drawGrid() {
  gridLayer.clearLayers();
  const b = map.getBounds(), c = map.getCenter();
  if (!isFinite(c.lat) || map.getZoom() < 8) return;
  const widthM = enu({lat_deg: c.lat, lon_deg: b.getWest(), height_m: 0}, c.lat, b.getEast(), 0).e;
  const raw = widthM / 8, decade = Math.pow(10, Math.floor(Math.log10(raw))), m = raw / decade;
  const step = (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * decade;
  const o = {lat_deg: c.lat, lon_deg: c.lng, height_m: 0};
  const west = enu(o, c.lat, b.getWest(), 0).e, east = enu(o, c.lat, b.getEast(), 0).e;
  const south = enu(o, b.getSouth(), c.lng, 0).n, north = enu(o, b.getNorth(), c.lng, 0).n;
  const style = {color: '#c8c8c0', weight: 1, interactive: false, className: 'grid-line'};
  for (let e = Math.ceil(west / step) * step; e <= east; e += step)
    L.polyline([offset(c.lat, c.lng, e, south), offset(c.lat, c.lng, e, north)], style).addTo(gridLayer);
  for (let n = Math.ceil(south / step) * step; n <= north; n += step)
    L.polyline([offset(c.lat, c.lng, west, n), offset(c.lat, c.lng, east, n)], style).addTo(gridLayer);
}
function fitView() {
  const points = Object.values(S.refs).map((r) => [r.lat_deg, r.lon_deg]);
  for (const p of Object.values(S.poses)) points.push([p.lat_deg, p.lon_deg]);
  for (const t of Object.values(S.targets)) points.push([t.latest.lat_deg, t.latest.lon_deg]);
  if (points.length < 2) return;
  map.fitBounds(L.latLngBounds(points).pad(0.15));
  fittedOnce = true;
}

// ---- reference points --------------------------------------------------------------------------
async function loadReferencePoints() {
  const list = await api('/api/v1/referencePoints?page_size=1000');
  for (const r of list.reference_points) {
    const id = r.name.replace(/^referencePoints\//, '');
    S.refs[id] = r;
    L.circleMarker([r.lat_deg, r.lon_deg], {radius: 7, color: '#1c7ed6', fillOpacity: 0.6,
                                            className: 'ref-marker'})
        .bindTooltip(`${esc(id)} (σ ${r.sigma_m} m)`, {permanent: true, direction: 'right'})
        .addTo(map);
  }
}
function nearestRef(p) {
  let best = null, bestD = REF_MATCH_M;
  for (const [id, r] of Object.entries(S.refs)) {
    const d = enu(r, p.lat_deg, p.lon_deg, p.height_m);
    const dist = Math.hypot(d.e, d.n, d.u);
    if (dist < bestD) { best = {id, d, dist}; bestD = dist; }
  }
  return best;
}

/// Runs `work`, adding its duration to S.busyMs: the page's own cost of the stream.
function busy(work) {
  const t0 = performance.now();
  try { work(); } finally { S.busyMs += performance.now() - t0; }
}

/// The last RECENT_S seconds of every tracker's stored positions (QueryTargetPositions), so a
/// page opened after the tracker stopped still shows where the targets were.
const RECENT_S = 10;
async function loadRecentPositions() {
  const trackers = await api('/api/v1/trackers?page_size=100');
  const start = new Date(Date.now() - RECENT_S * 1000).toISOString();
  for (const t of trackers.trackers) {
    // end_time far ahead: simulated stamps run ahead of the clock at --speed > 1.
    const page = await api(`/api/v1/trackers/${encodeURIComponent(t.tracker_id)}/positions` +
                           `?page_size=1000&start_time=${start}&end_time=2100-01-01T00:00:00Z`);
    for (const q of page.target_positions) {
      const cov = q.covariance_enu_m2.length === 9 ? q.covariance_enu_m2 : [0, 0, 0, 0, 0];
      takePosition(Object.assign({}, q, {
        time_ns: Date.parse(q.time) * 1e6, cov_ee_m2: cov[0], cov_en_m2: cov[1],
        cov_nn_m2: cov[4], calibration_version: Number(q.calibration_version),
        observation_sequence: Number(q.observation_sequence)}));
    }
  }
}

// ---- the live feed -----------------------------------------------------------------------------
function calState(p) {
  if (!p.calibration) return 'cal-none';
  const t = S.trackers[trackerId(p.tracker)];
  return t && t.current_calibration === p.calibration ? 'cal-current' : 'cal-old';
}
const CAL_COLOUR = {'cal-none': '#d9480f', 'cal-old': '#e6a700', 'cal-current': '#2b8a3e'};

function takePosition(p) {
  S.received++;
  if (!p.target_id) {  // a reference sighting (positioning's include_references)
    const ref = nearestRef(p);
    if (!ref) return;
    const list = (S.refSightings[ref.id] = S.refSightings[ref.id] || []);
    list.push({e: ref.d.e, n: ref.d.n, dist: ref.dist, calibration: p.calibration, p});
    if (list.length > 400) list.shift();
    S.plotsDirty = true;
    return;
  }
  const key = p.tracker + '|' + p.target_id;
  let t = S.targets[key];
  if (!t) t = S.targets[key] = {latest: p, track: [], lastTrackNs: 0, dirty: true};
  t.latest = p;
  t.dirty = true;
  if (p.time_ns - t.lastTrackNs >= TRACK_STEP_MS * 1e6) {
    t.track.push([p.lat_deg, p.lon_deg]);
    if (t.track.length > TRACK_POINTS) t.track.shift();
    t.lastTrackNs = p.time_ns;
    const pose = S.poses[trackerId(p.tracker)];
    if (pose) {
      const d = enu(pose, p.lat_deg, p.lon_deg, p.height_m);
      S.rangeSamples.push({range: Math.hypot(d.e, d.n, d.u),
                           sigma: Math.hypot(p.sigma_east_m, p.sigma_north_m), p});
      if (S.rangeSamples.length > SAMPLES_MAX) S.rangeSamples.shift();
      S.plotsDirty = true;
    }
  }
}

function popupHtml(p) {
  const row = (label, cls, value, text) =>
      `<tr><td>${label}</td><td class="${cls}" data-value="${esc(value)}">${esc(text)}</td></tr>`;
  return `<b>${esc(p.target_id)}</b> · ${esc(trackerId(p.tracker))}<table class="position-popup"
      data-observation-sequence="${p.observation_sequence}">` +
      row('lat', 'pop-lat', p.lat_deg, p.lat_deg.toFixed(8) + '°') +
      row('lon', 'pop-lon', p.lon_deg, p.lon_deg.toFixed(8) + '°') +
      row('height', 'pop-height', p.height_m, p.height_m.toFixed(3) + ' m') +
      row('σ east', 'pop-sigma-east', p.sigma_east_m, p.sigma_east_m.toFixed(3) + ' m') +
      row('σ north', 'pop-sigma-north', p.sigma_north_m, p.sigma_north_m.toFixed(3) + ' m') +
      row('σ up', 'pop-sigma-up', p.sigma_up_m, p.sigma_up_m.toFixed(3) + ' m') +
      row('time', 'pop-time', p.time_ns, new Date(p.time_ns / 1e6).toISOString()) +
      row('calibration', 'pop-calibration', p.calibration,
          p.calibration ? `${p.calibration.split('/').pop()} v${p.calibration_version}` : 'none') +
      '</table>';
}

function drawTargets() {
  for (const t of Object.values(S.targets)) {
    if (!t.dirty) continue;
    t.dirty = false;
    S.drawn++;
    const p = t.latest, state = calState(p), colour = CAL_COLOUR[state];
    if (!t.marker) {
      t.trackLine = L.polyline(t.track, {weight: 1.5, opacity: 0.6, interactive: false}).addTo(map);
      t.ellipse = L.polygon(ellipse(p), {weight: 1, fillOpacity: 0.15, interactive: false}).addTo(map);
      t.marker = L.circleMarker([p.lat_deg, p.lon_deg], {radius: 6, fillOpacity: 0.9,
                                                         className: 'target-marker'}).addTo(map);
      t.marker.bindPopup(() => popupHtml(t.latest));
    }
    t.marker.setLatLng([p.lat_deg, p.lon_deg]);
    t.ellipse.setLatLngs(ellipse(p));
    t.trackLine.setLatLngs(t.track);
    for (const layer of [t.marker, t.ellipse, t.trackLine]) layer.setStyle({color: colour});
    const el = t.marker.getElement();
    if (el && el.dataset.cal !== state) {
      el.classList.remove('cal-none', 'cal-old', 'cal-current');
      el.classList.add(state);
      el.dataset.cal = state;
    }
  }
  if (!fittedOnce) fitView();
}

// The feed is opened with a single-use ticket, asked for with the token in the Authorization
// header: EventSource cannot set headers, and a token in a URL would end up in logs. A ticket
// works once, so after an error the page closes the feed and opens it again with a new ticket.
const FEED_RETRY_MS = 1000;
async function openFeed() {
  const badge = document.getElementById('feed-state');
  const retry = () => {
    badge.textContent = 'reconnecting'; badge.className = 'badge down';
    setTimeout(openFeed, FEED_RETRY_MS);
  };
  let ticket;
  try {
    ticket = (await api('/api/v1/events/tickets', {method: 'POST'})).ticket;
  } catch (err) {
    console.warn(err.message);
    return retry();
  }
  const feed = new EventSource('/api/v1/events?ticket=' + encodeURIComponent(ticket));
  feed.onopen = () => { badge.textContent = 'live'; badge.className = 'badge live'; };
  feed.onerror = () => { feed.close(); retry(); };
  feed.addEventListener('positions', (e) => busy(() => {
    const data = JSON.parse(e.data);
    S.dropped = data.dropped;
    for (const p of data.positions) takePosition(p);
  }));
  feed.addEventListener('trackers', (e) => takeTrackers(JSON.parse(e.data)));
  feed.addEventListener('runs', (e) => takeRuns(JSON.parse(e.data).calibration_runs));
}

// ---- trackers ----------------------------------------------------------------------------------
const trackerMarkers = {};
function takeTrackers(data) {
  const before = S.trackers;
  S.trackers = {};
  for (const t of data.trackers) S.trackers[t.tracker_id] = t;
  S.poses = data.poses || {};
  for (const [id, pose] of Object.entries(S.poses)) {
    const icon = L.divIcon({className: 'tracker-marker', iconSize: [22, 22],
                            html: `<div class="tracker-icon" style="transform: rotate(${pose.heading_deg}deg)">▲</div>`});
    if (!trackerMarkers[id]) {
      trackerMarkers[id] = L.marker([pose.lat_deg, pose.lon_deg], {icon, title: id})
          .bindTooltip(id, {direction: 'left'}).addTo(map);
    } else {
      trackerMarkers[id].setLatLng([pose.lat_deg, pose.lon_deg]).setIcon(icon);
    }
  }
  for (const [id, t] of Object.entries(S.trackers)) {
    const old = before[id];
    if (t.current_calibration && (!old || old.current_calibration !== t.current_calibration ||
                                  !S.calibrations[id])) {
      loadCalibration(id, t.current_calibration);
      for (const target of Object.values(S.targets)) target.dirty = true;  // recolour
    }
  }
  renderTrackers();
}
async function loadCalibration(id, name) {
  try {
    S.calibrations[id] = await api('/api/v1/' + name);
    const list = await api(`/api/v1/trackers/${encodeURIComponent(id)}/calibrations?page_size=5`);
    S.calibrations[id].recent = list.calibrations;
    renderTrackers();
  } catch (err) { console.warn(err.message); }
}
function parameterRows(cal) {
  const order = cal.covariance_order || [], n = order.length;
  return (cal.estimated || []).map((name) => {
    const i = order.indexOf(name), variance = i >= 0 ? cal.covariance[i * n + i] : NaN;
    const value = cal.parameters[name], sigma = Math.sqrt(variance);
    const deg = name.endsWith('_rad');
    const f = (v) => deg ? (v * 180 / Math.PI).toFixed(4) + '°' : v.toFixed(4) + (name.endsWith('_m') ? ' m' : '');
    return `<tr><td>${esc(name)}</td><td>${f(value)}</td><td>± ${f(sigma)}</td></tr>`;
  }).join('');
}
function renderTrackers() {
  const now = Date.now();
  const panel = document.getElementById('trackers');
  const open = [...panel.querySelectorAll('details')].map((d) => d.open);  // kept across renders
  panel.innerHTML = Object.values(S.trackers).map((t) => {
    const cal = S.calibrations[t.tracker_id];
    const seen = t.last_seen_time ? ((now - Date.parse(t.last_seen_time)) / 1000).toFixed(0) + ' s ago' : 'never';
    const clock = Number(t.clock_offset_ns) !== 0
        ? `<tr><td>clock offset</td><td>${(Number(t.clock_offset_ns) / 1e6).toFixed(1)} ms${t.clock_offset_warning ? ' ⚠' : ''}</td></tr>` : '';
    const recent = cal && cal.recent ? cal.recent.map((c) =>
        `<tr><td>v${c.version}</td><td>${esc(c.calibration_id)}</td><td>${c.active ? 'current' :
          (S.mayActivate ? `<button class="activate" data-name="${esc(c.name)}">Activate</button>` : '')}</td></tr>`).join('') : '';
    return `<div class="card tracker-panel" data-tracker="${esc(t.tracker_id)}">
      <b>${esc(t.tracker_id)}</b>
      <table>
        <tr><td>calibration</td><td class="cal-version" data-version="${t.current_calibration_version}">${
          t.current_calibration ? esc(t.current_calibration.split('/').pop()) + ' v' + t.current_calibration_version : 'none'}</td></tr>
        <tr><td>last seen</td><td>${seen}</td></tr>
        <tr><td>positions stored</td><td>${t.target_positions_stored}</td></tr>
        <tr><td>gaps</td><td>${t.position_gaps}</td></tr>${clock}${t.degraded ? `
        <tr class="degraded"><td>degraded ⚠</td><td>${(t.degraded_reasons || []).map(esc).join('<br>')}</td></tr>` : ''}
      </table>
      ${cal ? `<table>${parameterRows(cal)}</table><div class="report">${esc(cal.observability.text || '')}</div>` : ''}
      ${recent ? `<details><summary>calibrations</summary><table>${recent}</table></details>` : ''}
      <details><summary>counters</summary><table>${Object.entries(t.counters).sort().map(([k, v]) =>
        `<tr><td>${esc(k)}</td><td>${esc(v)}</td></tr>`).join('')}</table></details>
    </div>`;
  }).join('');
  panel.querySelectorAll('details').forEach((d, i) => { d.open = Boolean(open[i]); });
  for (const button of document.querySelectorAll('button.activate')) {
    button.onclick = async () => {
      if (!confirm(`Make ${button.dataset.name} the tracker's current calibration?`)) return;
      try { await api('/api/v1/' + button.dataset.name + ':activate', {method: 'POST'}); }
      catch (err) { alert(err.message); }
    };
  }
  const select = document.getElementById('run-tracker');
  const ids = Object.keys(S.trackers);
  if (select.options.length !== ids.length)
    select.innerHTML = ids.map((id) => `<option>${esc(id)}</option>`).join('');
}

// ---- runs --------------------------------------------------------------------------------------
function runFraction(r) {
  if (r.state === 'SUCCEEDED') return 1;
  return r.sightings_needed > 0 ? Math.min(r.sightings_collected / r.sightings_needed, 1) : 0;
}
function takeRuns(runs) {
  S.runs = runs;
  document.getElementById('runs').innerHTML = runs.slice(0, 8).map((r) => {
    const f = runFraction(r);
    return `<div class="run ${esc(r.state)}" data-run="${esc(r.name)}" data-state="${esc(r.state)}">
      ${esc(r.name.split('/').pop())} · ${esc(r.model.replace('ATTITUDE_MODEL_', '').toLowerCase())} ·
      <b>${esc(r.state)}</b> ${r.sightings_collected}/${r.sightings_needed}
      <div class="bar"><div class="run-progress" data-fraction="${f.toFixed(3)}" style="width:${(100 * f).toFixed(1)}%"></div></div>
      ${r.error_message ? `<small>${esc(r.error_message)}</small>` : ''}</div>`;
  }).join('');
  const done = runs.find((r) => r.state === 'SUCCEEDED');
  if (done && done.name !== S.residualRun) {
    S.residualRun = done.name;
    api('/api/v1/' + done.name + '/residuals').then((list) => {
      S.residuals = {run: done, list};
      S.plotsDirty = true;
    }).catch((err) => console.warn(err.message));
  }
}
function setUpRunDialog() {
  const dialog = document.getElementById('run-dialog');
  document.getElementById('start-run').onclick = () => dialog.showModal();
  dialog.addEventListener('close', async () => {
    if (dialog.returnValue !== 'confirm') return;
    const tracker = document.getElementById('run-tracker').value;
    const body = {model: document.getElementById('run-model').value,
                  collect: {count: Number(document.getElementById('run-count').value), timeout: '60s'}};
    try {
      await api(`/api/v1/trackers/${encodeURIComponent(tracker)}/calibrationRuns`,
                {method: 'POST', body: JSON.stringify(body), headers: {'Content-Type': 'application/json'}});
    } catch (err) { alert(err.message); }
  });
}

// ---- plots (SVG) -------------------------------------------------------------------------------
function svg(w, h, inner) { return `<svg viewBox="0 0 ${w} ${h}" xmlns="http://www.w3.org/2000/svg">${inner}</svg>`; }
function drawResiduals() {
  const ids = Object.keys(S.refs).sort();
  const fits = S.residuals ? S.residuals.list : [];
  const calibration = S.residuals ? S.residuals.run.calibration : null;
  const size = 170, pad = 18;
  const panels = ids.map((id, k) => {
    const sightings = S.refSightings[id] || [];
    const before = sightings.filter((s) => !s.calibration);
    const after = sightings.filter((s) => calibration && s.calibration === calibration);
    const fit = fits.filter((f) => f.reference_id === id);
    let max = 0.5;
    for (const s of [...before, ...after]) max = Math.max(max, Math.abs(s.e), Math.abs(s.n));
    for (const f of fit) max = Math.max(max, Math.abs(f.residual_e_m), Math.abs(f.residual_n_m));
    const scale = (size / 2 - pad) / max, x0 = k * (size + 10) + size / 2, y0 = size / 2;
    const dot = (e, n, cls) => `<circle class="${cls}" cx="${(x0 + e * scale).toFixed(1)}" cy="${(y0 - n * scale).toFixed(1)}" r="2.5"/>`;
    return `<rect x="${x0 - size / 2}" y="0" width="${size}" height="${size}" fill="none" stroke="#ccc"/>
      <line x1="${x0 - size / 2}" y1="${y0}" x2="${x0 + size / 2}" y2="${y0}" stroke="#ddd"/>
      <line x1="${x0}" y1="0" x2="${x0}" y2="${size}" stroke="#ddd"/>
      <text x="${x0 - size / 2 + 4}" y="12">${esc(id)} · ±${max.toFixed(1)} m</text>
      <text x="${x0 - size / 2 + 4}" y="${size - 4}">before ${before.length} · after ${after.length} · fit ${fit.length}</text>
      ${before.map((s) => dot(s.e, s.n, 'res-before')).join('')}
      ${after.map((s) => dot(s.e, s.n, 'res-after')).join('')}
      ${fit.map((f) => dot(f.residual_e_m, f.residual_n_m, 'res-fit')).join('')}`;
  }).join('');
  const style = '<style>.res-before{fill:none;stroke:#d9480f}.res-after{fill:#2b8a3e}.res-fit{fill:#1c7ed6;opacity:.6}</style>';
  document.getElementById('residuals').innerHTML =
      ids.length ? svg(Math.max(ids.length, 1) * (size + 10), size, style + panels) : '<small>no reference points</small>';
}
function drawErrorVsRange() {
  const samples = S.rangeSamples, w = 360, h = 180, pad = 30;
  const refs = [];
  for (const [id, list] of Object.entries(S.refSightings)) {
    const pose = Object.values(S.poses)[0];
    if (!pose) break;
    for (const s of list.slice(-40)) {
      const d = enu(pose, s.p.lat_deg, s.p.lon_deg, s.p.height_m);
      refs.push({range: Math.hypot(d.e, d.n, d.u), error: s.dist, state: calState(s.p), id});
    }
  }
  let maxR = 100, maxE = 0.5;
  for (const s of samples) { maxR = Math.max(maxR, s.range); maxE = Math.max(maxE, s.sigma); }
  for (const r of refs) { maxR = Math.max(maxR, r.range); maxE = Math.max(maxE, r.error); }
  const x = (r) => pad + r / maxR * (w - pad - 8), y = (e) => h - pad + 8 - e / maxE * (h - pad - 8);
  const dots = samples.map((s) => `<circle cx="${x(s.range).toFixed(1)}" cy="${y(s.sigma).toFixed(1)}" r="1.5" fill="${CAL_COLOUR[calState(s.p)]}"/>`).join('');
  const crosses = refs.map((r) => `<rect x="${(x(r.range) - 3).toFixed(1)}" y="${(y(r.error) - 3).toFixed(1)}" width="6" height="6" fill="none" stroke="${CAL_COLOUR[r.state]}"/>`).join('');
  const axes = `<line x1="${pad}" y1="${h - pad + 8}" x2="${w - 8}" y2="${h - pad + 8}" stroke="#888"/>
    <line x1="${pad}" y1="8" x2="${pad}" y2="${h - pad + 8}" stroke="#888"/>
    <text x="${w - 8}" y="${h - 6}" text-anchor="end">range ${maxR.toFixed(0)} m</text>
    <text x="2" y="16">${maxE.toFixed(2)} m</text><text x="${pad + 4}" y="${h - pad}">0</text>`;
  document.getElementById('error-range').innerHTML = svg(w, h, axes + dots + crosses);
}

// ---- start -------------------------------------------------------------------------------------
async function whoAmI() {
  try {
    const me = await api('/api/v1/whoami');
    S.mayRun = me.may_run;
    S.mayActivate = me.may_activate;
    document.getElementById('identity').textContent = `${me.name} (${me.role})`;
    document.getElementById('identity').dataset.role = me.role;
    document.getElementById('start-run').hidden = !me.may_run;
    return true;
  } catch (err) {
    if (err.status !== 401) throw err;
    document.getElementById('token-form').hidden = false;
    return false;
  }
}
async function main() {
  const config = await api('/api/v1/config');
  S.tokensRequired = config.tokens_required;
  setUpMap(config.tile_url);
  setUpRunDialog();
  document.getElementById('token-form').onsubmit = (e) => {
    e.preventDefault();
    sessionStorage.setItem('ldst-token', document.getElementById('token-input').value);
    location.hash = '';
    location.reload();
  };
  if (!(await whoAmI())) return;
  await loadReferencePoints();
  openFeed();
  await loadRecentPositions().catch((err) => console.warn(err.message));
  setInterval(() => busy(() => {
    drawTargets();
    const now = performance.now();
    if (S.plotsDirty && now - S.plotsDrawnAt >= PLOTS_EVERY_MS) {
      S.plotsDirty = false;
      S.plotsDrawnAt = now;
      drawResiduals();
      drawErrorVsRange();
    }
  }), DRAW_EVERY_MS);
  // Responsiveness: how late a 100 ms timer fires, worst since S.lagMaxMs was last reset.
  S.lagMaxMs = 0;
  let tick = performance.now();
  setInterval(() => {
    const now = performance.now();
    S.lagMaxMs = Math.max(S.lagMaxMs, now - tick - 100);
    tick = now;
  }, 100);
  let drawnBefore = 0;
  setInterval(() => {
    document.getElementById('stat-received').textContent = S.received;
    document.getElementById('stat-dropped').textContent = S.dropped;
    document.getElementById('stat-drawn').textContent = S.drawn - drawnBefore;
    drawnBefore = S.drawn;
  }, 1000);
  drawResiduals();
  drawErrorVsRange();
}
main().catch((err) => { console.error(err.message); document.getElementById('feed-state').textContent = err.message; });
