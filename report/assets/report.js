// sceneglue report page: renders the JSON in #report-data (written by
// report/report_page.cc). Ours, no library, no network: the page must open
// offline from a file:// URL. window.sceneglueReport exposes the viewer for
// the browser test (tests/report/check_report_page.py).
(function () {
  'use strict';
  const data = JSON.parse(document.getElementById('report-data').textContent);
  const app = document.getElementById('app');

  function el(tag, attrs, children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === 'text') e.textContent = v;
      else if (k === 'class') e.className = v;
      else e.setAttribute(k, v);
    }
    for (const c of children || []) if (c != null) e.appendChild(typeof c === 'string' ? document.createTextNode(c) : c);
    return e;
  }
  function fmt(v) {
    if (typeof v === 'number') {
      if (Number.isInteger(v)) return String(v);
      return v.toFixed(Math.abs(v) >= 100 ? 1 : 3);
    }
    if (typeof v === 'boolean') return v ? 'yes' : 'no';
    return v == null ? '' : String(v);
  }
  function section(id, title, children) {
    const s = el('section', { id: id }, [el('h2', { text: title })].concat(children));
    app.appendChild(s);
    return s;
  }

  // ---- header and summary -------------------------------------------------
  document.title = data.title || 'sceneglue report';
  const header = el('header', {}, [el('h1', { text: data.title || 'sceneglue report' }),
    el('div', { class: 'meta', id: 'made-by',
      text: 'made by sceneglue ' + (data.version || '?') + (data.command ? ': ' + data.command : '') +
        (data.created ? ' (' + data.created + ')' : '') })]);
  document.body.insertBefore(header, app);

  if (data.summary && data.summary.length) {
    const rows = data.summary.map(r => el('tr', { 'data-key': r.key, 'data-value': JSON.stringify(r.value) },
      [el('td', { text: r.label }), el('td', { class: 'value', text: fmt(r.value) })]));
    const parts = [el('table', { class: 'summary', id: 'summary-table' }, rows)];
    if (data.stages && data.stages.length) {
      const head = el('tr', {}, ['stage', 'seconds', 'result'].map(t => el('th', { text: t })));
      const body = data.stages.map(s => el('tr', { 'data-stage': s.name }, [el('td', { text: s.name }),
        el('td', { text: s.skipped ? 'skipped' : fmt(s.seconds) }), el('td', { text: s.result || '' })]));
      parts.push(el('table', { id: 'stages-table' }, [head].concat(body)));
    }
    if (data.options && Object.keys(data.options).length) {
      const rows2 = Object.entries(data.options).map(([k, v]) => el('tr', {}, [el('td', { text: k }), el('td', { text: fmt(v) })]));
      parts.push(el('table', { id: 'options-table' }, [el('tr', {}, [el('th', { text: 'option' }), el('th', { text: 'value' })])].concat(rows2)));
    }
    section('summary', 'Summary', [el('div', { class: 'grid' }, parts)]);
  }
  for (const n of data.notes || []) app.appendChild(el('p', { class: 'note', text: n }));

  // ---- sortable tables ------------------------------------------------------
  function sortableTable(id, columns, rows, rowAttrs) {
    const table = el('table', { id: id });
    const head = el('tr');
    columns.forEach((c, ci) => {
      const th = el('th', { class: 'sortable', text: c.title, 'data-column': c.key });
      th.addEventListener('click', () => {
        const asc = !th.classList.contains('sorted-asc');
        head.querySelectorAll('th').forEach(t => t.classList.remove('sorted-asc', 'sorted-desc'));
        th.classList.add(asc ? 'sorted-asc' : 'sorted-desc');
        const trs = Array.from(table.querySelectorAll('tr[data-row]'));
        trs.sort((a, b) => {
          const x = a.children[ci].dataset.sort, y = b.children[ci].dataset.sort;
          const nx = parseFloat(x), ny = parseFloat(y);
          const r = (!isNaN(nx) && !isNaN(ny)) ? nx - ny : String(x).localeCompare(String(y));
          return asc ? r : -r;
        });
        trs.forEach(t => table.appendChild(t));
      });
      head.appendChild(th);
    });
    table.appendChild(head);
    rows.forEach((r, ri) => {
      const tr = el('tr', Object.assign({ 'data-row': ri }, rowAttrs ? rowAttrs(r) : {}));
      for (const c of columns) {
        const v = r[c.key];
        const td = el('td', {});
        td.dataset.sort = v == null ? '' : (typeof v === 'boolean' ? (v ? 1 : 0) : v);
        if (c.render) { const x = c.render(v, r); if (x) td.appendChild(x); } else td.textContent = fmt(v);
        tr.appendChild(td);
      }
      table.appendChild(tr);
    });
    return table;
  }
  const yesNo = v => el('span', { class: v ? 'yes' : 'no', text: v ? 'yes' : 'no' });

  // ---- 3D view --------------------------------------------------------------
  const viewer = {};
  if (data.cameras && data.cameras.length) {
    const canvas = el('canvas', { id: 'viewer', width: 1200, height: 520 });
    const info = el('div', { id: 'camera-info' });
    const note = data.points ? (data.points.shown < data.points.total ?
      'showing ' + data.points.shown + ' of ' + data.points.total + ' points (subsampled)' :
      data.points.total + ' points') : '';
    section('view', '3D view', [el('div', { id: 'viewer-wrap' }, [canvas, info]),
      el('p', { class: 'note', text: note + '; ' + data.cameras.length +
        ' cameras. Drag: rotate, shift+drag or right drag: pan, wheel: zoom, click a camera: its name and stats.' })]);
    setupViewer(canvas, info);
  }

  function setupViewer(canvas, info) {
    const P = data.points ? data.points.xyz : [], C = data.points ? data.points.rgb : [];
    const cams = data.cameras;
    // Scene centre and size: median and 90th percentile distance of points (cameras without points).
    const src = P.length ? P : cams.flatMap(c => c.center);
    const n = src.length / 3;
    const med = [0, 1, 2].map(k => { const v = []; for (let i = 0; i < n; ++i) v.push(src[3 * i + k]); v.sort((a, b) => a - b); return v[n >> 1]; });
    const dist = []; for (let i = 0; i < n; ++i) dist.push(Math.hypot(src[3 * i] - med[0], src[3 * i + 1] - med[1], src[3 * i + 2] - med[2]));
    dist.sort((a, b) => a - b);
    const radius = Math.max(dist[Math.floor(0.9 * (n - 1))] || 1, 1e-6);
    // Start looking as the first camera does (its rotation cam_from_world), from behind it.
    let R = cams[0].cam_from_world_rotation.slice();
    let target = med.slice(), distance = 2.5 * radius;
    const frustumDepth = 0.08 * radius;
    const ctx = canvas.getContext('2d');
    let screenCams = [];
    function mul(A, B) { const O = new Array(9); for (let r = 0; r < 3; ++r) for (let c = 0; c < 3; ++c) O[3 * r + c] = A[3 * r] * B[c] + A[3 * r + 1] * B[3 + c] + A[3 * r + 2] * B[6 + c]; return O; }
    function rotX(a) { const c = Math.cos(a), s = Math.sin(a); return [1, 0, 0, 0, c, -s, 0, s, c]; }
    function rotY(a) { const c = Math.cos(a), s = Math.sin(a); return [c, 0, s, 0, 1, 0, -s, 0, c]; }
    function project(x, y, z, W, H, F) {
      const dx = x - target[0], dy = y - target[1], dz = z - target[2];
      const vx = R[0] * dx + R[1] * dy + R[2] * dz, vy = R[3] * dx + R[4] * dy + R[5] * dz;
      const vz = R[6] * dx + R[7] * dy + R[8] * dz + distance;
      if (vz <= 1e-3 * radius) return null;
      return [W / 2 + F * vx / vz, H / 2 + F * vy / vz];
    }
    function draw() {
      const W = canvas.clientWidth || canvas.width, H = canvas.height;
      if (canvas.width !== W) canvas.width = W;
      const F = 0.9 * Math.max(W, H);
      const img = ctx.createImageData(W, H);
      const buf = img.data;
      for (let i = 0; i < buf.length; i += 4) { buf[i] = 16; buf[i + 1] = 20; buf[i + 2] = 28; buf[i + 3] = 255; }
      for (let i = 0, m = P.length / 3; i < m; ++i) {
        const p = project(P[3 * i], P[3 * i + 1], P[3 * i + 2], W, H, F);
        if (!p) continue;
        const px = Math.round(p[0]), py = Math.round(p[1]);
        for (let oy = 0; oy < 2; ++oy) for (let ox = 0; ox < 2; ++ox) {
          const X = px + ox, Y = py + oy;
          if (X < 0 || Y < 0 || X >= W || Y >= H) continue;
          const o = 4 * (Y * W + X);
          buf[o] = C[3 * i]; buf[o + 1] = C[3 * i + 1]; buf[o + 2] = C[3 * i + 2];
        }
      }
      ctx.putImageData(img, 0, 0);
      screenCams = [];
      cams.forEach((cam, ci) => {
        // Frustum corners: world = center + R^T * (corner in camera coordinates).
        const Rc = cam.cam_from_world_rotation, c = cam.center;
        const toWorld = v => [c[0] + Rc[0] * v[0] + Rc[3] * v[1] + Rc[6] * v[2], c[1] + Rc[1] * v[0] + Rc[4] * v[1] + Rc[7] * v[2],
          c[2] + Rc[2] * v[0] + Rc[5] * v[1] + Rc[8] * v[2]];
        const d = frustumDepth, sx = d * cam.width / (2 * cam.focal), sy = d * cam.height / (2 * cam.focal);
        const corners = [[-sx, -sy, d], [sx, -sy, d], [sx, sy, d], [-sx, sy, d]].map(toWorld).map(w => project(w[0], w[1], w[2], W, H, F));
        const apex = project(c[0], c[1], c[2], W, H, F);
        if (!apex || corners.some(q => !q)) return;
        ctx.strokeStyle = cam.selected ? '#ffd400' : '#ff5050';
        ctx.lineWidth = cam.selected ? 2 : 1;
        ctx.beginPath();
        for (const q of corners) { ctx.moveTo(apex[0], apex[1]); ctx.lineTo(q[0], q[1]); }
        ctx.moveTo(corners[0][0], corners[0][1]);
        for (const q of corners.slice(1).concat([corners[0]])) ctx.lineTo(q[0], q[1]);
        ctx.stroke();
        screenCams.push({ index: ci, x: apex[0], y: apex[1] });
      });
    }
    function select(ci) {
      cams.forEach((c, i) => { c.selected = i === ci; });
      const c = cams[ci];
      info.textContent = c.name + ': ' + c.observations + ' observations, mean reprojection error ' + fmt(c.reprojection_error_px) + ' px';
      info.dataset.name = c.name;
      draw();
    }
    let drag = null;
    canvas.addEventListener('contextmenu', e => e.preventDefault());
    canvas.addEventListener('mousedown', e => { drag = { x: e.clientX, y: e.clientY, x0: e.clientX, y0: e.clientY, pan: e.shiftKey || e.button === 2 }; });
    window.addEventListener('mouseup', e => {
      if (!drag) return;
      const moved = Math.hypot(e.clientX - drag.x0, e.clientY - drag.y0);
      drag = null;
      if (moved > 3) return;
      const r = canvas.getBoundingClientRect();
      const x = e.clientX - r.left, y = e.clientY - r.top;
      let best = -1, bestD = 15;
      for (const s of screenCams) { const d = Math.hypot(s.x - x, s.y - y); if (d < bestD) { bestD = d; best = s.index; } }
      if (best >= 0) select(best);
    });
    window.addEventListener('mousemove', e => {
      if (!drag) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      drag.x = e.clientX; drag.y = e.clientY;
      if (drag.pan) {
        // Move the target in the view plane: view axes are the rows of R.
        const s = distance / (0.9 * Math.max(canvas.width, canvas.height));
        for (let k = 0; k < 3; ++k) target[k] -= s * (dx * R[k] + dy * R[3 + k]);
      } else {
        R = mul(mul(rotX(-dy * 0.01), rotY(dx * 0.01)), R);
      }
      draw();
    });
    canvas.addEventListener('wheel', e => { e.preventDefault(); distance *= Math.exp(0.001 * e.deltaY); draw(); }, { passive: false });
    window.addEventListener('resize', draw);
    draw();
    viewer.cameraScreenPosition = ci => {
      const s = screenCams.find(q => q.index === ci);
      if (!s) return null;
      const r = canvas.getBoundingClientRect();
      return [r.left + s.x, r.top + s.y];
    };
    viewer.visibleCameras = () => screenCams.filter(s => s.x >= 0 && s.y >= 0 && s.x < canvas.width && s.y < canvas.height).map(s => s.index);
    viewer.redraw = draw;
  }

  // ---- images -----------------------------------------------------------------
  if (data.images && data.images.length) {
    const cols = [{ key: 'name', title: 'image' },
      { key: 'thumbnail', title: 'thumbnail', render: v => v ? el('img', { class: 'thumb', src: v, alt: '' }) : null },
      { key: 'keypoints', title: 'keypoints' }, { key: 'matched_pairs', title: 'matched pairs' },
      { key: 'registered', title: 'registered', render: yesNo }, { key: 'observations', title: 'observations' },
      { key: 'reprojection_error_px', title: 'mean reproj. error (px)' }];
    const rows = data.images.map(r => Object.assign({}, r, { thumbnail: r.thumbnail || '' }));
    rows.forEach(r => { if (r.thumbnail === '') delete r.thumbnail; });
    section('images', 'Images (' + data.images.length + ')', [el('div', { class: 'scroll' },
      [sortableTable('image-table', cols, rows, r => ({ 'data-name': r.name, 'data-registered': r.registered ? 1 : 0 }))])]);
  }

  // ---- pairs --------------------------------------------------------------------
  if (data.pairs && data.pairs.names.length) {
    const names = data.pairs.names, N = names.length;
    const cell = Math.max(1, Math.min(24, Math.floor(600 / N)));
    const canvas = el('canvas', { id: 'pair-matrix', width: N * cell, height: N * cell, 'data-rows': N, 'data-cols': N });
    const pairInfo = el('div', { id: 'pair-info' });
    const inl = new Float64Array(N * N), raw = new Float64Array(N * N);
    for (const [i, j, v] of data.pairs.verified) { inl[i * N + j] = v; inl[j * N + i] = v; }
    for (const [i, j, v] of data.pairs.raw) { raw[i * N + j] = v; raw[j * N + i] = v; }
    let maxV = 1; for (const v of inl) maxV = Math.max(maxV, v);
    const ctx = canvas.getContext('2d');
    ctx.fillStyle = '#f0f1f4'; ctx.fillRect(0, 0, N * cell, N * cell);
    for (let i = 0; i < N; ++i) for (let j = 0; j < N; ++j) {
      const v = inl[i * N + j];
      if (raw[i * N + j] > 0 && v === 0) ctx.fillStyle = '#f2b8b8';
      else if (v > 0) { const t = Math.log1p(v) / Math.log1p(maxV); ctx.fillStyle = 'rgb(' + Math.round(230 - 200 * t) + ',' + Math.round(240 - 140 * t) + ',' + Math.round(250 - 90 * t) + ')'; }
      else continue;
      ctx.fillRect(j * cell, i * cell, cell, cell);
    }
    canvas.addEventListener('mousemove', e => {
      const r = canvas.getBoundingClientRect();
      const j = Math.floor((e.clientX - r.left) / cell), i = Math.floor((e.clientY - r.top) / cell);
      if (i < 0 || j < 0 || i >= N || j >= N) return;
      pairInfo.textContent = names[i] + ' - ' + names[j] + ': ' + raw[i * N + j] + ' matches, ' + inl[i * N + j] + ' verified inliers';
    });
    const pics = (data.pair_pictures || []).map(p => el('figure', { 'data-pair': p.name0 + ' ' + p.name1 }, [
      el('figcaption', { text: p.name0 + ' - ' + p.name1 + ' (' + p.why + '): ' + p.raw_matches + ' matches, ' + p.inliers + ' verified' }),
      p.raw_picture ? el('img', { src: p.raw_picture, alt: 'raw matches' }) : null,
      p.verified_picture ? el('img', { src: p.verified_picture, alt: 'verified matches' }) : null]));
    section('pairs', 'Pairs', [el('p', { class: 'note', text: N + ' x ' + N + ' images; colour: verified inliers (log scale), pink: matched but not verified. ' + data.pairs.num_pairs + ' matched pairs, ' + data.pairs.num_verified + ' verified.' }),
      canvas, pairInfo, el('div', { class: 'pictures' }, pics)]);
  }

  // ---- histograms ---------------------------------------------------------------
  if (data.histograms && data.histograms.length) {
    const charts = data.histograms.map(h => {
      const W = 280, H = 140, pad = 24;
      const svg = document.createElementNS('http://www.w3.org/2000/svg', 'svg');
      svg.setAttribute('width', W); svg.setAttribute('height', H);
      const maxC = Math.max(1, ...h.counts), bw = (W - pad) / h.counts.length;
      h.counts.forEach((c, i) => {
        const r = document.createElementNS('http://www.w3.org/2000/svg', 'rect');
        const bh = (H - pad) * c / maxC;
        r.setAttribute('x', pad + i * bw); r.setAttribute('y', H - pad - bh);
        r.setAttribute('width', Math.max(1, bw - 1)); r.setAttribute('height', bh); r.setAttribute('fill', '#4a77c9');
        const t = document.createElementNS('http://www.w3.org/2000/svg', 'title');
        t.textContent = fmt(h.edges[i]) + ' - ' + fmt(h.edges[i + 1]) + ': ' + c;
        r.appendChild(t); svg.appendChild(r);
      });
      for (const [x, txt, anchor] of [[pad, fmt(h.edges[0]), 'start'], [W, fmt(h.edges[h.edges.length - 1]), 'end']]) {
        const t = document.createElementNS('http://www.w3.org/2000/svg', 'text');
        t.setAttribute('x', x); t.setAttribute('y', H - 8); t.setAttribute('font-size', 10); t.setAttribute('text-anchor', anchor);
        t.textContent = txt; svg.appendChild(t);
      }
      return el('div', { class: 'hist', 'data-histogram': h.key }, [el('div', { text: h.title + ' (' + h.total + ')' }), svg]);
    });
    section('histograms', 'Distributions', [el('div', { class: 'grid' }, charts)]);
  }

  // ---- localization -----------------------------------------------------------
  if (data.queries) {
    const cols = [{ key: 'name', title: 'query' }, { key: 'success', title: 'localized', render: yesNo },
      { key: 'retrieved', title: 'retrieved' }, { key: 'matches', title: 'matches' },
      { key: 'correspondences_2d3d', title: '2D-3D' }, { key: 'inliers', title: 'inliers' },
      { key: 'ransac_iterations', title: 'RANSAC iterations' }, { key: 'position_error_m', title: 'position error (m)' },
      { key: 'rotation_error_deg', title: 'rotation error (deg)' }, { key: 'pose', title: 'pose (qw qx qy qz tx ty tz)' },
      { key: 'picture', title: 'inliers', render: (v, r) => v ? el('details', {}, [el('summary', { text: 'show' }), el('img', { src: v, alt: r.name, style: 'max-width:480px' })]) : null }];
    const rows = data.queries.map(q => Object.assign({}, q, { pose: q.pose ? q.pose.map(x => x.toFixed(4)).join(' ') : '' }));
    const ok = data.queries.filter(q => q.success).length;
    section('localization', 'Localization: ' + ok + ' of ' + data.queries.length + ' queries localized',
      [el('div', { class: 'scroll' }, [sortableTable('query-table', cols, rows, r => ({ 'data-name': r.name, 'data-success': r.success ? 1 : 0 }))])]);
  }

  // ---- batch --------------------------------------------------------------------
  if (data.scenes) {
    const cols = [{ key: 'images', title: 'scene' }, { key: 'status', title: 'status' },
      { key: 'registered', title: 'registered' }, { key: 'total', title: 'images' }, { key: 'points', title: 'points' },
      { key: 'mean_track_length', title: 'track length' }, { key: 'mean_reprojection_error_px', title: 'reproj. error (px)' },
      { key: 'seconds', title: 'wall time (s)' },
      { key: 'report', title: 'report', render: v => v ? el('a', { href: v, text: 'open' }) : null }];
    section('scenes', 'Scenes (' + data.scenes.length + ')', [sortableTable('scene-table', cols, data.scenes, r => ({ 'data-status': r.status }))]);
  }

  window.sceneglueReport = { data: data, viewer: viewer };
  document.body.dataset.ready = '1';
})();
