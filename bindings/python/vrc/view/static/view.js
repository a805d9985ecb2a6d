// vrc view: the transfer-function editor page. Plain JavaScript, no
// framework. The same module runs the web page (startPage, over a
// WebSocket) and the Jupyter widget (the default export, anywidget's
// render, over the widget's comm). The protocol is in controller.py.

const TF_W = 520, TF_H = 220, PAD = 10, HIT = 8;

// ---- transports: send(obj); onjson(fn); onframe(fn(meta, Uint8Array)) ----

export function wsTransport(url) {
  const t = { handlers: { json: [], frame: [], open: [], close: [] } };
  const ws = new WebSocket(url);
  ws.binaryType = "arraybuffer";
  const queue = [];
  ws.onopen = () => { queue.splice(0).forEach((m) => ws.send(m)); t.handlers.open.forEach((f) => f()); };
  ws.onclose = () => t.handlers.close.forEach((f) => f());
  ws.onmessage = (ev) => {
    if (typeof ev.data === "string") {
      const msg = JSON.parse(ev.data);
      t.handlers.json.forEach((f) => f(msg));
    } else {
      const dv = new DataView(ev.data);
      const n = dv.getUint32(0);
      const meta = JSON.parse(new TextDecoder().decode(new Uint8Array(ev.data, 4, n)));
      const png = new Uint8Array(ev.data, 4 + n);
      t.handlers.frame.forEach((f) => f(meta, png));
    }
  };
  t.send = (obj) => { const s = JSON.stringify(obj); if (ws.readyState === 1) ws.send(s); else queue.push(s); };
  t.on = (kind, fn) => t.handlers[kind].push(fn);
  t.close = () => ws.close();
  t.opened = () => ws.readyState === 1;
  return t;
}

function commTransport(model) {
  const t = { handlers: { json: [], frame: [], open: [], close: [] } };
  const onmsg = (msg, buffers) => {
    if (msg && msg.type === "frame" && buffers && buffers.length) {
      const b = buffers[0];
      const png = new Uint8Array(b.buffer, b.byteOffset, b.byteLength);
      t.handlers.frame.forEach((f) => f(msg, png));
    } else {
      t.handlers.json.forEach((f) => f(msg));
    }
  };
  model.on("msg:custom", onmsg);
  t.send = (obj) => model.send(obj);
  t.on = (kind, fn) => { t.handlers[kind].push(fn); if (kind === "open") setTimeout(fn, 0); };
  t.close = () => model.off("msg:custom", onmsg);
  return t;
}

// ---- the editor ------------------------------------------------------------

function el(tag, attrs, ...kids) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k === "class") e.className = v; else if (k === "text") e.textContent = v; else e.setAttribute(k, v);
  }
  kids.forEach((k) => e.appendChild(k));
  return e;
}


function download(name, blob) {
  const a = el("a", { download: name });
  a.href = URL.createObjectURL(blob);
  document.body.appendChild(a);
  a.click();
  setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
}

function base64(bytes) {
  let s = "";
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  return btoa(s);
}

export function createEditor(root, transport) {
  const imageCanvas = el("canvas", { class: "vrc-image", width: 512, height: 512 });
  const progress = el("progress", { class: "vrc-progress", max: "1", value: "0" });
  progress.hidden = true;
  const status = el("div", { class: "vrc-status" });
  const tfCanvas = el("canvas", { class: "vrc-tf", width: TF_W, height: TF_H });
  const logBox = el("input", { type: "checkbox", class: "vrc-log" });
  const color = el("input", { type: "color", class: "vrc-color", value: "#ffffff" });
  const pointInfo = el("span", { class: "vrc-point" });
  const presetSel = el("select", { class: "vrc-preset" }, el("option", { value: "", text: "preset…" }));
  const fileInput = el("input", { type: "file", class: "vrc-file" });
  const saveButtons = ["vrc", "paraview", "slicer"].map((f) =>
    el("button", { "data-save": f, class: "vrc-save-" + f, text: { vrc: "vrc JSON", paraview: "ParaView", slicer: "Slicer .vp" }[f] }));
  const savePng = el("button", { class: "vrc-save-png", text: "image PNG" });
  const lightAz = el("input", { type: "range", min: "-180", max: "180", value: "45", class: "vrc-light-az" });
  const lightEl = el("input", { type: "range", min: "-89", max: "89", value: "30", class: "vrc-light-el" });
  const lightRow = el("div", { class: "vrc-row vrc-light" }, el("span", { text: "light azimuth" }), lightAz,
    el("span", { text: "elevation" }), lightEl);
  lightRow.hidden = true;
  const title = el("div", { class: "vrc-title" });
  const view = el("div", { class: "vrc-view" },
    el("div", { class: "vrc-left" }, imageCanvas, progress, status),
    el("div", { class: "vrc-right" }, title, tfCanvas,
      el("div", { class: "vrc-row" }, el("label", {}, logBox, document.createTextNode(" log scale")),
        el("label", {}, document.createTextNode("colour "), color), pointInfo),
      el("div", { class: "vrc-row" }, presetSel, fileInput),
      el("div", { class: "vrc-row" }, el("span", { text: "save" }), ...saveButtons, savePng),
      lightRow,
      el("div", { class: "vrc-help", text: "Histogram: click to add an opacity point, drag to move it, " +
        "double-click or right-click to delete it; the colour input colours the selected point. " +
        "Drag on the image to orbit. Drop a TF file (vrc JSON, ParaView, Slicer .vp, Voreen, Inviwo) on the page." })));
  root.appendChild(view);

  const api = {
    tf: null, hist: null, view: null, light: null, storage: null, size: 512, airValue: null,
    frames: 0, framesFull: 0, progressShown: 0, lastMeta: null, timings: [], errors: [], selected: -1,
    lastFullPng: null, lastFile: null,
  };
  let seq = 0, inflight = null, pending = {}, settleWaiters = [], frameWaiters = [];
  const sentAt = new Map(); // update id -> {t, kind}, for the edit-to-pixels time
  const ictx = imageCanvas.getContext("2d");
  const tctx = tfCanvas.getContext("2d");

  // -- TF axis mapping
  const xToPx = (x) => PAD + (x - api.tf.range[0]) / (api.tf.range[1] - api.tf.range[0]) * (TF_W - 2 * PAD);
  const pxToX = (p) => api.tf.range[0] + (p - PAD) / (TF_W - 2 * PAD) * (api.tf.range[1] - api.tf.range[0]);
  const aToPx = (a) => PAD + (1 - a) * (TF_H - 2 * PAD);
  const pxToA = (p) => Math.min(1, Math.max(0, 1 - (p - PAD) / (TF_H - 2 * PAD)));
  api.pointToClient = (i) => {
    const r = tfCanvas.getBoundingClientRect(), p = api.tf.points[i];
    return [r.left + xToPx(p[0]) * r.width / TF_W, r.top + aToPx(p[1]) * r.height / TF_H];
  };
  api.valueToClient = (x, a) => {
    const r = tfCanvas.getBoundingClientRect();
    return [r.left + xToPx(x) * r.width / TF_W, r.top + aToPx(a) * r.height / TF_H];
  };

  function drawTF() {
    const c = tctx;
    c.clearRect(0, 0, TF_W, TF_H);
    if (!api.tf) return;
    if (api.hist) {
      const counts = api.hist.counts, n = counts.length, log = logBox.checked;
      const f = log ? (v) => Math.log1p(v) : (v) => v;
      const max = Math.max(1, ...counts.map(f));
      c.fillStyle = "#4a4d55";
      const bw = (TF_W - 2 * PAD) / n;
      for (let i = 0; i < n; i++) {
        const h = f(counts[i]) / max * (TF_H - 2 * PAD);
        c.fillRect(PAD + i * bw, TF_H - PAD - h, Math.max(1, bw), h);
      }
    }
    if (api.airValue !== null) {
      // --air: the caches hold no sample at or below it, so the TF there shows nothing
      const w = Math.min(TF_W - PAD, xToPx(api.airValue)) - PAD;
      if (w > 0) { c.fillStyle = "rgba(0, 0, 0, 0.5)"; c.fillRect(PAD, PAD, w, TF_H - 2 * PAD); }
    }
    const pts = api.tf.points;
    const grad = c.createLinearGradient(PAD, 0, TF_W - PAD, 0);
    for (const p of pts) {
      const t = Math.min(1, Math.max(0, (p[0] - api.tf.range[0]) / (api.tf.range[1] - api.tf.range[0])));
      grad.addColorStop(t, p[2]);
    }
    c.beginPath();
    c.moveTo(PAD, aToPx(pts[0][1]));
    for (const p of pts) c.lineTo(xToPx(p[0]), aToPx(p[1]));
    c.lineTo(TF_W - PAD, aToPx(pts[pts.length - 1][1]));
    c.lineTo(TF_W - PAD, TF_H - PAD);
    c.lineTo(PAD, TF_H - PAD);
    c.closePath();
    c.globalAlpha = 0.45; c.fillStyle = grad; c.fill(); c.globalAlpha = 1;
    c.beginPath();
    c.moveTo(PAD, aToPx(pts[0][1]));
    for (const p of pts) c.lineTo(xToPx(p[0]), aToPx(p[1]));
    c.lineTo(TF_W - PAD, aToPx(pts[pts.length - 1][1]));
    c.strokeStyle = "#eee"; c.lineWidth = 1.5; c.stroke();
    pts.forEach((p, i) => {
      c.beginPath();
      c.arc(xToPx(p[0]), aToPx(p[1]), i === api.selected ? 6 : 4.5, 0, 2 * Math.PI);
      c.fillStyle = p[2]; c.fill();
      c.strokeStyle = i === api.selected ? "#fff" : "#000"; c.lineWidth = 1.5; c.stroke();
    });
    c.fillStyle = "#99a"; c.font = "11px sans-serif";
    c.fillText(fmt(api.tf.range[0]), PAD, TF_H - 1);
    const hi = fmt(api.tf.range[1]);
    c.fillText(hi, TF_W - PAD - c.measureText(hi).width, TF_H - 1);
    if (api.selected >= 0 && api.selected < pts.length) {
      const p = pts[api.selected];
      pointInfo.textContent = "value " + fmt(p[0]) + ", opacity " + p[1].toFixed(3);
    } else pointInfo.textContent = "";
  }
  const fmt = (v) => (Math.abs(v) >= 100 ? v.toFixed(0) : v.toPrecision(3));

  // -- sending: one update in flight at most, newer changes merged
  function schedule(change) {
    Object.assign(pending, change);
    flush();
  }
  function flush() {
    if (inflight || Object.keys(pending).length === 0) return;
    const msg = Object.assign({ type: "update", id: ++seq }, pending);
    pending = {};
    const tfKind = msg.tf_phase === "drag" ? "tf_drag" : "tf";
    inflight = { id: seq, t: performance.now(), kind: msg.view ? (msg.view.phase === "drag" ? "orbit" : "view") : (msg.tf ? tfKind : "light") };
    sentAt.set(seq, inflight);
    if (sentAt.size > 64) sentAt.delete(sentAt.keys().next().value);
    transport.send(msg);
  }
  function release(id) {
    if (inflight && id >= inflight.id) inflight = null;
    flush();
    checkSettled();
  }
  function checkSettled() {
    if (!inflight && Object.keys(pending).length === 0 && api.lastMeta && api.lastMeta.quality === "full") {
      settleWaiters.splice(0).forEach((f) => f(api.lastMeta));
    }
  }
  // Resolves once no update is pending and the last frame is a full one.
  api.settle = () => new Promise((res) => { settleWaiters.push(res); checkSettled(); });
  // Resolves with the timing of the first frame drawn for update `id` or later.
  api.waitFrame = (id) => new Promise((res) => frameWaiters.push({ id, res }));
  api.lastId = () => seq;
  // phase "drag" while a control point is dragged (the server answers with
  // the full view's every k-th ray, a quick preview), else "end": a full frame
  api.sendTF = (phase) => schedule({ tf: api.tf, tf_phase: phase === "drag" ? "drag" : "end" });
  api.setTF = (tf) => { api.tf = tf; api.selected = -1; drawTF(); api.sendTF(); };
  api.setView = (v) => { api.view = Object.assign({}, api.view, v); schedule({ view: Object.assign({}, api.view) }); };
  api.imagePixels = () => ictx.getImageData(0, 0, imageCanvas.width, imageCanvas.height).data;
  api.alphaSum = () => { const d = api.imagePixels(); let s = 0; for (let i = 3; i < d.length; i += 4) s += d[i]; return s; };

  // -- receiving
  transport.on("json", (msg) => {
    if (msg.type === "init") {
      api.hist = msg.histogram; api.tf = msg.tf; api.view = Object.assign({ phase: "end" }, msg.view);
      api.storage = msg.storage; api.size = msg.size; api.light = msg.light;
      imageCanvas.width = imageCanvas.height = msg.size;
      status.style.maxWidth = msg.size + "px";
      const air = msg.volume.air_threshold, win = msg.volume.window;
      api.airValue = air ? win[0] + air * (win[1] - win[0]) : null;  // in voxel values, as the TF's x
      title.textContent = "volume " + msg.volume.dims.join("×") + " " + msg.volume.dtype + ", window " +
        fmt(win[0]) + "…" + fmt(win[1]) + (air ? ", air ≤ " + fmt(api.airValue) : "") + " · " + msg.storage;
      msg.presets.forEach((p) => presetSel.appendChild(el("option", { value: p, text: p })));
      if (msg.light) { lightRow.hidden = false; lightAz.value = msg.light[0]; lightEl.value = msg.light[1]; }
      drawTF();
      schedule({ tf: api.tf, view: api.view, light: api.light });
    } else if (msg.type === "tf") {
      api.setTF(msg.tf);
      setStatus("TF " + (msg.name || ""));
    } else if (msg.type === "file") {
      api.lastFile = msg;
      download(msg.name, new Blob([msg.text], { type: msg.mime }));
    } else if (msg.type === "progress") {
      progress.hidden = false; progress.value = msg.fraction;
      api.progressShown++;
      // a build is under way: a newer update may be sent (it cancels the build)
      if (inflight && msg.id === inflight.id) { inflight = null; flush(); }
    } else if (msg.type === "cancelled") {
      release(msg.id);
    } else if (msg.type === "error") {
      api.errors.push(msg.message);
      setStatus(msg.message, true);
      if (msg.id !== undefined) release(msg.id);
    }
  });
  transport.on("frame", async (meta, png) => {
    const tRecv = performance.now();
    const sent = sentAt.get(meta.id) || null;
    sentAt.delete(meta.id);
    const blob = new Blob([png], { type: "image/png" });
    const bmp = await createImageBitmap(blob);
    ictx.clearRect(0, 0, imageCanvas.width, imageCanvas.height);
    ictx.imageSmoothingEnabled = true;
    ictx.drawImage(bmp, 0, 0, imageCanvas.width, imageCanvas.height);
    bmp.close();
    const tDrawn = performance.now();
    api.frames++;
    api.lastMeta = meta;
    if (meta.quality === "full") { api.framesFull++; api.lastFullPng = blob; progress.hidden = true; }
    const timing = { id: meta.id, kind: sent ? sent.kind : "late", quality: meta.quality,
      total_ms: sent ? tDrawn - sent.t : null, receive_ms: sent ? tRecv - sent.t : null,
      draw_ms: tDrawn - tRecv, composite_ms: meta.composite_ms, encode_ms: meta.encode_ms,
      build_ms: meta.build_ms, server_ms: meta.server_ms, bytes: png.length, width: meta.width, height: meta.height };
    api.timings.push(timing);
    if (api.timings.length > 2000) api.timings.shift();
    transport.send({ type: "drawn", id: meta.id, draw_ms: timing.draw_ms, total_ms: timing.total_ms });
    frameWaiters = frameWaiters.filter((w) => (meta.id >= w.id ? (w.res(timing), false) : true));
    setStatus(meta.width + "×" + meta.height + " " + meta.quality + " · composite " + meta.composite_ms.toFixed(1) +
      " ms · encode " + meta.encode_ms.toFixed(1) + " ms" + (meta.build_ms ? " · build " + meta.build_ms.toFixed(0) + " ms" : "") +
      (timing.total_ms ? " · edit to pixels " + timing.total_ms.toFixed(1) + " ms" : ""));
    release(meta.id);
  });
  transport.on("open", () => transport.send({ type: "hello" }));
  function setStatus(text, error) { status.textContent = text; status.classList.toggle("error", !!error); }

  // -- the TF editor over the histogram
  let drag = -1, dragMoved = false;
  const local = (ev) => { const r = tfCanvas.getBoundingClientRect(); return [(ev.clientX - r.left) * TF_W / r.width, (ev.clientY - r.top) * TF_H / r.height]; };
  const hit = (px, py) => {
    let best = -1, bd = HIT * HIT;
    api.tf.points.forEach((p, i) => {
      const dx = xToPx(p[0]) - px, dy = aToPx(p[1]) - py, d = dx * dx + dy * dy;
      if (d <= bd) { bd = d; best = i; }
    });
    return best;
  };
  function sortKeeping(p) { api.tf.points.sort((a, b) => a[0] - b[0]); return api.tf.points.indexOf(p); }
  tfCanvas.addEventListener("pointerdown", (ev) => {
    if (!api.tf || ev.button !== 0) return;
    const [px, py] = local(ev);
    let i = hit(px, py);
    if (i < 0) {
      const x = Math.min(api.tf.range[1], Math.max(api.tf.range[0], pxToX(px)));
      const p = [x, pxToA(py), api.selected >= 0 ? api.tf.points[api.selected][2] : color.value];
      api.tf.points.push(p);
      i = sortKeeping(p);
      api.sendTF();
    }
    api.selected = drag = i;
    color.value = api.tf.points[i][2];
    tfCanvas.setPointerCapture(ev.pointerId);
    drawTF();
  });
  tfCanvas.addEventListener("pointermove", (ev) => {
    if (drag < 0) return;
    const [px, py] = local(ev);
    const p = api.tf.points[drag];
    p[0] = Math.min(api.tf.range[1], Math.max(api.tf.range[0], pxToX(px)));
    p[1] = pxToA(py);
    api.selected = drag = sortKeeping(p);
    dragMoved = true;
    drawTF();
    api.sendTF("drag");
  });
  // the release: a full frame of the TF as dragged
  const endDrag = () => { if (drag >= 0 && dragMoved) api.sendTF("end"); drag = -1; dragMoved = false; };
  tfCanvas.addEventListener("pointerup", endDrag);
  tfCanvas.addEventListener("pointercancel", endDrag);
  const remove = (ev) => {
    ev.preventDefault();
    const [px, py] = local(ev);
    const i = hit(px, py);
    if (i >= 0 && api.tf.points.length > 2) {
      api.tf.points.splice(i, 1);
      api.selected = -1;
      drawTF();
      api.sendTF();
    }
  };
  tfCanvas.addEventListener("dblclick", remove);
  tfCanvas.addEventListener("contextmenu", remove);
  color.addEventListener("input", () => {
    if (api.selected < 0) return;
    api.tf.points[api.selected][2] = color.value;
    drawTF();
    api.sendTF();
  });
  logBox.addEventListener("change", drawTF);

  // -- presets, files, saving
  presetSel.addEventListener("change", () => {
    if (presetSel.value) transport.send({ type: "preset", name: presetSel.value });
    presetSel.value = "";
  });
  async function sendFile(file) {
    const bytes = new Uint8Array(await file.arrayBuffer());
    transport.send({ type: "load_tf", name: file.name, data: base64(bytes) });
  }
  fileInput.addEventListener("change", () => { if (fileInput.files.length) sendFile(fileInput.files[0]); fileInput.value = ""; });
  view.addEventListener("dragover", (ev) => { ev.preventDefault(); view.classList.add("vrc-drop"); });
  view.addEventListener("dragleave", () => view.classList.remove("vrc-drop"));
  view.addEventListener("drop", (ev) => {
    ev.preventDefault();
    view.classList.remove("vrc-drop");
    if (ev.dataTransfer.files.length) sendFile(ev.dataTransfer.files[0]);
  });
  saveButtons.forEach((b) => b.addEventListener("click", () =>
    transport.send({ type: "save_tf", format: b.getAttribute("data-save"), tf: api.tf })));
  savePng.addEventListener("click", () => { if (api.lastFullPng) download("vrc-view.png", api.lastFullPng); });

  // -- orbit by dragging on the image; coarse cache while dragging
  let orbit = null;
  imageCanvas.addEventListener("pointerdown", (ev) => {
    if (ev.button !== 0 || !api.view) return;
    orbit = { x: ev.clientX, y: ev.clientY, az: api.view.azimuth, el: api.view.elevation };
    imageCanvas.setPointerCapture(ev.pointerId);
    imageCanvas.classList.add("dragging");
  });
  imageCanvas.addEventListener("pointermove", (ev) => {
    if (!orbit) return;
    api.setView({ azimuth: orbit.az - (ev.clientX - orbit.x) * 0.5,
      elevation: Math.max(-89, Math.min(89, orbit.el + (ev.clientY - orbit.y) * 0.5)), phase: "drag" });
  });
  const endOrbit = () => {
    if (!orbit) return;
    orbit = null;
    imageCanvas.classList.remove("dragging");
    api.setView({ phase: "end" });
  };
  imageCanvas.addEventListener("pointerup", endOrbit);
  imageCanvas.addEventListener("pointercancel", endOrbit);

  // -- light direction (reflection-cube caches: no rebuild)
  const sendLight = () => { api.light = [Number(lightAz.value), Number(lightEl.value)]; schedule({ light: api.light }); };
  lightAz.addEventListener("input", sendLight);
  lightEl.addEventListener("input", sendLight);

  api.close = () => { transport.close(); view.remove(); };
  return api;
}

export function startPage(root, token) {
  const proto = location.protocol === "https:" ? "wss:" : "ws:";
  const t = wsTransport(proto + "//" + location.host + "/ws?token=" + encodeURIComponent(token));
  window.vrcView = createEditor(root, t);
  return window.vrcView;
}

// anywidget's entry point: the same editor over the widget's comm.
export default {
  render({ model, el: root }) {
    const api = createEditor(root, commTransport(model));
    return () => api.close();
  },
};
