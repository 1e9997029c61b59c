// pystipple view: shows the frames the server draws and sends the user's input back.
// Frames arrive as single binary websocket messages (4-byte header length, JSON header,
// image); each is acknowledged once drawn, and the server keeps at most two unacknowledged.
"use strict";
(function () {
  const config = window.PYSTIPPLE_VIEW;
  const canvas = document.getElementById("view");
  const ctx = canvas.getContext("2d");
  canvas.width = config.width;
  canvas.height = config.height;
  canvas.style.width = config.width + "px";   // CSS pixels = image pixels
  canvas.style.height = config.height + "px";
  const VIEW_KEYS = {a: "anterior", p: "posterior", l: "left", r: "right", s: "superior", i: "inferior"};
  const STYLES = ["shade", "stipple", "color-stipple"];

  // What tests and the benchmark read.
  const stats = {
    frames: 0, stills: 0, moving: 0, bytes: 0, latencies: [], stillDelays: [], renderMs: [],
    lastHeader: null, lastStill: null, connected: false, saved: [], errors: [],
    lastMoveTime: null, lastMoveSeq: 0,
  };
  window.pystippleView = stats;

  let seq = 0;
  const inputTimes = new Map();   // seq of a moving input -> when it was sent
  let socket = null;
  let drawnId = 0;

  function send(message) {
    if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(message));
  }
  function sendInput(message, moving) {
    seq += 1;
    message.seq = seq;
    if (moving) {
      const now = performance.now();
      inputTimes.set(seq, now);
      stats.lastMoveTime = now;
      stats.lastMoveSeq = seq;
    }
    send(message);
  }

  function connect() {
    const scheme = location.protocol === "https:" ? "wss:" : "ws:";
    socket = new WebSocket(`${scheme}//${location.host}/ws?token=${encodeURIComponent(config.token)}`);
    socket.binaryType = "arraybuffer";
    socket.onopen = () => { stats.connected = true; status("connected"); };
    socket.onclose = () => { stats.connected = false; status("disconnected: the server has stopped"); };
    socket.onmessage = (event) => {
      if (typeof event.data === "string") onText(JSON.parse(event.data));
      else onFrame(event.data);
    };
  }

  async function onFrame(buffer) {
    const view = new DataView(buffer);
    const size = view.getUint32(0, false);
    const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4, size)));
    const blob = new Blob([new Uint8Array(buffer, 4 + size)], {type: header.mime});
    try {
      const bitmap = await createImageBitmap(blob, {colorSpaceConversion: "none", premultiplyAlpha: "none"});
      if (header.frame > drawnId) {   // frames decode concurrently: never draw an older one over a newer
        drawnId = header.frame;
        ctx.drawImage(bitmap, 0, 0);
        account(header, buffer.byteLength);
      }
      bitmap.close();
    } finally {
      send({type: "ack", frame: header.frame});
    }
  }

  function account(header, bytes) {
    const now = performance.now();
    stats.frames += 1;
    stats.bytes += bytes;
    stats.lastHeader = header;
    if (stats.renderMs.length < 100000) stats.renderMs.push(header.render_ms);
    for (const [s, t] of inputTimes) {
      if (s <= header.input) { stats.latencies.push(now - t); inputTimes.delete(s); }
    }
    if (header.still) {
      stats.stills += 1;
      stats.lastStill = header;
      if (stats.lastMoveTime !== null && header.input >= stats.lastMoveSeq) {
        stats.stillDelays.push(now - stats.lastMoveTime);
        stats.lastMoveTime = null;
      }
    } else {
      stats.moving += 1;
    }
    fps.push(now);
    while (fps.length && fps[0] < now - 1000) fps.shift();
    status(`frame ${header.frame} ${header.still ? "(still, PNG)" : "(moving, JPEG)"} \u00b7 ` +
           `${fps.length} frames/s \u00b7 drawn in ${header.render_ms.toFixed(0)} ms`);
  }
  const fps = [];

  function status(text) { document.getElementById("status").textContent = text; }

  function onText(message) {
    if (message.type === "hello") {
      document.getElementById("title").textContent = message.title;
      document.getElementById("save-name").textContent = `to ${message.save}`;
      buildPanel(message);
    } else if (message.type === "state") {
      updatePanel(message);
    } else if (message.type === "saved") {
      stats.saved.push(message.name);
      document.getElementById("save-name").textContent = `saved ${message.name}`;
    } else if (message.type === "error") {
      stats.errors.push(message.message);
      status(message.message);
    }
  }

  // -- the side panel --------------------------------------------------------------
  function buildPanel(state) {
    const views = document.getElementById("views");
    views.textContent = "";
    for (const [key, name] of Object.entries(VIEW_KEYS)) {
      const b = document.createElement("button");
      b.type = "button";
      b.textContent = `${name} (${key})`;
      b.dataset.view = name;
      b.onclick = () => sendInput({type: "view", name: name}, false);
      views.appendChild(b);
    }
    const body = document.querySelector("#structures tbody");
    body.textContent = "";
    for (const s of state.structures) {
      const tr = document.createElement("tr");
      tr.dataset.name = s.name;
      const cell = (node) => { const td = document.createElement("td"); td.appendChild(node); tr.appendChild(td); return node; };
      cell(document.createTextNode(s.name));
      const change = (fields) => sendInput(Object.assign({type: "structure", name: s.name}, fields), false);
      const visible = cell(checkbox("visible"));
      visible.onchange = () => change({visible: visible.checked});
      const style = cell(document.createElement("select"));
      style.className = "style";
      for (const name of STYLES) { const o = document.createElement("option"); o.value = o.textContent = name; style.appendChild(o); }
      style.onchange = () => change({style: style.value});
      const opacity = cell(document.createElement("input"));
      Object.assign(opacity, {type: "range", min: 0, max: 1, step: 0.05, className: "opacity"});
      opacity.onchange = () => change({opacity: parseFloat(opacity.value)});
      const lines = cell(checkbox("lines"));
      lines.onchange = () => change({lines: lines.checked});
      const tone = cell(checkbox("tone"));
      tone.onchange = () => change({tone: tone.checked});
      body.appendChild(tr);
    }
    const size = document.getElementById("texture-size");
    size.onchange = () => {
      const value = parseFloat(size.value);
      if (value >= 1 && value <= 4096) sendInput({type: "texture", size: value}, false);
    };
    updatePanel(state);
    for (const id of ["print-size", "dpi"]) document.getElementById(id).oninput = exportLinks;
    exportLinks();
  }

  function checkbox(name) {
    const box = document.createElement("input");
    box.type = "checkbox";
    box.className = name;
    return box;
  }

  function updatePanel(state) {
    for (const s of state.structures) {
      const tr = document.querySelector(`#structures tr[data-name="${CSS.escape(s.name)}"]`);
      if (!tr) continue;
      tr.querySelector(".visible").checked = s.visible;
      tr.querySelector(".style").value = s.style;
      tr.querySelector(".opacity").value = s.opacity;
      tr.querySelector(".lines").checked = s.lines;
      tr.querySelector(".tone").checked = s.tone;
    }
    document.getElementById("texture-size").value = state.texture_screen_size;
  }

  function exportLinks() {
    const params = new URLSearchParams({token: config.token});
    const printSize = document.getElementById("print-size").value.trim();
    const dpi = document.getElementById("dpi").value.trim();
    if (printSize) params.set("print_size", printSize);
    if (dpi) params.set("dpi", dpi);
    for (const fmt of ["png", "svg", "pdf"]) {
      document.getElementById(`export-${fmt}`).href = `export/${fmt}?${params}`;
    }
  }

  document.getElementById("save").onclick = () => sendInput({type: "save"}, false);

  // -- pointer, wheel and keys -----------------------------------------------------
  let drag = null;
  canvas.addEventListener("pointerdown", (e) => {
    drag = {mode: e.button === 2 || e.shiftKey ? "pan" : "orbit", x: e.clientX, y: e.clientY};
    canvas.setPointerCapture(e.pointerId);
    canvas.classList.add("dragging");
    canvas.focus();
    e.preventDefault();
  });
  canvas.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    if (dx === 0 && dy === 0) return;
    drag.x = e.clientX;
    drag.y = e.clientY;
    sendInput({type: drag.mode, dx: dx, dy: dy}, true);
  });
  const endDrag = () => {
    if (!drag) return;
    drag = null;
    canvas.classList.remove("dragging");
    send({type: "end"});
  };
  canvas.addEventListener("pointerup", endDrag);
  canvas.addEventListener("pointercancel", endDrag);
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  let wheelTimer = null;
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    const scale = e.deltaMode === 1 ? 40 : e.deltaMode === 2 ? 800 : 1;
    sendInput({type: "wheel", delta: e.deltaY * scale}, true);
    clearTimeout(wheelTimer);
    wheelTimer = setTimeout(() => send({type: "end"}), 150);
  }, {passive: false});
  document.addEventListener("keydown", (e) => {
    const tag = (e.target.tagName || "").toLowerCase();
    if (tag === "input" || tag === "select" || tag === "textarea" || e.ctrlKey || e.metaKey || e.altKey) return;
    const name = VIEW_KEYS[e.key.toLowerCase()];
    if (name) sendInput({type: "view", name: name}, false);
  });

  connect();
})();
