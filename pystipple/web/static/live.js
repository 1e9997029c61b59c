// pystipple view: the figure page connected to the server that sent it (loaded before
// figure.js).  Where figure.js draws with WebGL, each input goes to the server, which
// answers with the camera it leads to (and, after a panel change, each structure's drawing
// settings); at rest the page restarts its cube levels and says which edges it shows, so
// save and export draw its picture.  Where WebGL is missing, or with --server-render, the
// page shows the frames the server draws: single binary websocket messages (4-byte header
// length, JSON header, image), each acknowledged once drawn; the server keeps at most two
// unacknowledged.  Names are shown with textContent only.
"use strict";
(function () {
  const config = JSON.parse(document.getElementById("figure-data").textContent).live;
  window.PYSTIPPLE_VIEW = config;
  const VIEW_KEYS = pystippleInput.VIEW_KEYS;
  const STYLES = ["shade", "stipple", "color-stipple"];

  // What tests and the benchmark read.
  const stats = {
    mode: "starting", frames: 0, stills: 0, moving: 0, bytes: 0, latencies: [], stillDelays: [],
    renderMs: [], lastHeader: null, lastStill: null, connected: false, saved: [], errors: [],
    lastMoveTime: null, lastMoveSeq: 0, views: 0, rests: 0, lastRest: null, reason: "",
  };
  window.pystippleView = stats;

  let seq = 0;
  const inputTimes = new Map();   // seq of a moving input -> when it was sent
  let socket = null;
  let api = null;                 // figure.js's drawing, once WebGL is up
  let canvas = null, ctx = null;
  let drawnId = 0;
  let restedVersion = -1;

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

  function connect(draw) {
    if (socket) { socket.onclose = null; socket.close(); }
    const scheme = location.protocol === "https:" ? "wss:" : "ws:";
    const query = `token=${encodeURIComponent(config.token)}&draw=${draw}`;
    const ws = new WebSocket(`${scheme}//${location.host}/ws?${query}`);
    socket = ws;
    ws.binaryType = "arraybuffer";
    ws.onopen = () => { stats.connected = true; status("connected"); };
    ws.onclose = () => { stats.connected = false; status("disconnected: the server has stopped"); };
    ws.onmessage = (event) => {
      if (typeof event.data === "string") onText(JSON.parse(event.data));
      else onFrame(event.data);
    };
  }

  // -- frames drawn by the server --------------------------------------------------
  async function onFrame(buffer) {
    const view = new DataView(buffer);
    const size = view.getUint32(0, false);
    const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4, size)));
    const blob = new Blob([new Uint8Array(buffer, 4 + size)], {type: header.mime});
    try {
      const bitmap = await createImageBitmap(blob, {colorSpaceConversion: "none", premultiplyAlpha: "none"});
      if (header.frame > drawnId && ctx) {   // frames decode concurrently: never draw an older one over a newer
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

  // -- views drawn here ----------------------------------------------------------------
  function onView(message) {
    if (!api) return;
    if (message.actors) api.setActors(message.actors, message.programs || {});
    api.setCamera(message.camera);
    stats.views += 1;
    for (const [s, t] of inputTimes) {
      if (s <= message.input) { stats.latencies.push(performance.now() - t); inputTimes.delete(s); }
    }
    if (message.still && (message.version !== restedVersion || message.actors)) {
      restedVersion = message.version;
      const cubes = api.rest();
      send({type: "rest", version: message.version, cubes: cubes});
      stats.rests += 1;
      stats.lastRest = {version: message.version, input: message.input, cubes: cubes};
      if (stats.lastMoveTime !== null && message.input >= stats.lastMoveSeq) {
        stats.stillDelays.push(performance.now() - stats.lastMoveTime);
        stats.lastMoveTime = null;
      }
      status(`drawn in this browser with WebGL \u00b7 at rest (view ${message.version})`);
    }
  }

  function status(text) { document.getElementById("status").textContent = text; }

  function onText(message) {
    if (message.type === "hello") {
      document.getElementById("title").textContent = message.title;
      buildPanel(message);
      document.getElementById("save-name").textContent = `to ${message.save}`;
    } else if (message.type === "state") {
      updatePanel(message);
    } else if (message.type === "view") {
      onView(message);
    } else if (message.type === "saved") {
      stats.saved.push(message.name);
      document.getElementById("save-name").textContent = `saved ${message.name}`;
    } else if (message.type === "error") {
      stats.errors.push(message.message);
      status(message.message);
    }
  }

  // -- the side panel: figure.html's, with the viewer's columns and sections --------------
  const element = (tag, props, text) => {
    const e = Object.assign(document.createElement(tag), props || {});
    if (text !== undefined) e.textContent = text;
    return e;
  };
  let panelBuilt = false;
  function buildPanel(state) {
    const views = document.getElementById("views");
    views.textContent = "";
    for (const [key, name] of Object.entries(VIEW_KEYS)) {
      const b = element("button", {type: "button"}, `${name} (${key})`);
      b.dataset.view = name;
      b.onclick = () => sendInput({type: "view", name: name}, false);
      views.appendChild(b);
    }
    const table = document.getElementById("structures");
    const head = table.querySelector("thead tr");
    head.textContent = "";
    for (const name of ["name", "show", "style", "opacity", "lines", "tone"]) head.appendChild(element("th", {}, name));
    const body = table.querySelector("tbody");
    body.textContent = "";
    for (const s of state.structures) {
      const tr = document.createElement("tr");
      tr.dataset.name = s.name;
      const cell = (node) => { const td = document.createElement("td"); td.appendChild(node); tr.appendChild(td); return node; };
      cell(document.createTextNode(s.name));
      const change = (fields) => sendInput(Object.assign({type: "structure", name: s.name}, fields), false);
      const visible = cell(element("input", {type: "checkbox", className: "visible"}));
      visible.onchange = () => change({visible: visible.checked});
      const style = cell(element("select", {className: "style"}));
      for (const name of STYLES) style.appendChild(element("option", {value: name}, name));
      style.onchange = () => change({style: style.value});
      const opacity = cell(element("input", {type: "range", min: 0, max: 1, step: 0.05, className: "opacity"}));
      opacity.onchange = () => change({opacity: parseFloat(opacity.value)});
      const lines = cell(element("input", {type: "checkbox", className: "lines"}));
      lines.onchange = () => change({lines: lines.checked});
      const tone = cell(element("input", {type: "checkbox", className: "tone"}));
      tone.onchange = () => change({tone: tone.checked});
      body.appendChild(tr);
    }
    if (!panelBuilt) addSections(table);
    panelBuilt = true;
    updatePanel(state);
    exportLinks();
  }

  function addSections(table) {
    const size = element("input", {id: "texture-size", type: "number", min: 1, max: 4096, step: 1});
    const label = element("label", {}, "texture screen size ");
    label.append(size, " px");
    table.after(label);
    size.onchange = () => {
      const value = parseFloat(size.value);
      if (value >= 1 && value <= 4096) sendInput({type: "texture", size: value}, false);
    };
    const section = element("section");
    section.appendChild(element("h2", {}, "Save and export"));
    const save = element("button", {id: "save", type: "button"}, "save scene");
    save.onclick = () => sendInput({type: "save"}, false);
    section.append(save, " ", element("span", {id: "save-name"}));
    const exports = element("div", {className: "export"});
    const printSize = element("input", {id: "print-size", type: "text", placeholder: "e.g. 180x120mm", size: 11});
    const dpi = element("input", {id: "dpi", type: "number", min: 1, max: 9600, placeholder: "300"});
    const l1 = element("label", {}, "print size "); l1.appendChild(printSize);
    const l2 = element("label", {}, " dpi "); l2.appendChild(dpi);
    const links = element("div");
    for (const fmt of ["png", "svg", "pdf"]) links.appendChild(element("a", {id: `export-${fmt}`, className: "button", download: ""}, fmt.toUpperCase()));
    exports.append(l1, l2, links);
    section.appendChild(exports);
    const download = document.getElementById("download");   // the figure's own PNG: export does it here
    const old = download ? download.closest("section") : null;
    if (old) old.replaceWith(section); else table.closest("section").after(section);
    for (const input of [printSize, dpi]) input.oninput = exportLinks;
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

  // -- pointer, wheel and keys (input.js): every input goes to the server --------------
  let wheelTimer = null;
  function bind(target) {
    canvas = target;
    pystippleInput.listen(target, {
      move: (mode, dx, dy) => sendInput({type: mode, dx: dx, dy: dy}, true),
      end: () => send({type: "end"}),
      wheel(delta) {
        sendInput({type: "wheel", delta: delta}, true);
        clearTimeout(wheelTimer);
        wheelTimer = setTimeout(() => send({type: "end"}), 150);
      },
      view: (name) => sendInput({type: "view", name: name}, false),
    });
  }

  // -- what figure.js calls --------------------------------------------------------------
  window.pystippleLive = {
    // The geometry, fetched once (the page's data holds the rest).
    geometry: async () => {
      const response = await fetch(`geometry?token=${encodeURIComponent(config.token)}`, {cache: "no-store"});
      if (!response.ok) throw new Error(`geometry: ${response.status}`);
      return new Uint8Array(await response.arrayBuffer());
    },
    ready: (drawing) => {
      api = drawing;
      stats.mode = "webgl";
      bind(api.canvas());
      connect("browser");
    },
    fallback: (reason, target) => {   // WebGL missing or lost, or --server-render
      api = null;
      stats.mode = "stream";
      stats.reason = reason;
      ctx = target.getContext("2d");
      drawnId = 0;
      bind(target);
      connect("server");
    },
  };
})();
