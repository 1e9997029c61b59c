// Pointer, wheel and keys over the picture, read the same way on both pages: figure.js
// turns its own camera, live.js sends each input to pystipple view's server.  A drag
// orbits (shift- or right-drag pans), the wheel zooms (its pixels; negative zooms in),
// the keys a p l r s i name the views.  Loaded before the page's own script.
"use strict";
(function () {
  const VIEW_KEYS = {a: "anterior", p: "posterior", l: "left", r: "right", s: "superior", i: "inferior"};
  let keySink = null;   // the newest sink takes the keys (one listener for the page)
  document.addEventListener("keydown", (e) => {
    const tag = (e.target.tagName || "").toLowerCase();
    if (!keySink || tag === "input" || tag === "select" || tag === "textarea" || e.ctrlKey || e.metaKey || e.altKey) return;
    const name = VIEW_KEYS[e.key.toLowerCase()];
    if (name) keySink.view(name);
  });
  // sink: {move(mode, dx, dy), end(), wheel(delta), view(name)}; mode is "orbit" or "pan".
  function listen(target, sink) {
    let drag = null;
    target.addEventListener("pointerdown", (e) => {
      drag = {mode: e.button === 2 || e.shiftKey ? "pan" : "orbit", x: e.clientX, y: e.clientY};
      target.setPointerCapture(e.pointerId);
      target.classList.add("dragging");
      target.focus();
      e.preventDefault();
    });
    target.addEventListener("pointermove", (e) => {
      if (!drag) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      if (dx === 0 && dy === 0) return;
      drag.x = e.clientX;
      drag.y = e.clientY;
      sink.move(drag.mode, dx, dy);
    });
    const end = () => {
      if (!drag) return;
      drag = null;
      target.classList.remove("dragging");
      sink.end();
    };
    target.addEventListener("pointerup", end);
    target.addEventListener("pointercancel", end);
    target.addEventListener("contextmenu", (e) => e.preventDefault());
    target.addEventListener("wheel", (e) => {
      e.preventDefault();
      const scale = e.deltaMode === 1 ? 40 : e.deltaMode === 2 ? 800 : 1;
      sink.wheel(e.deltaY * scale);
    }, {passive: false});
    keySink = sink;
  }
  window.pystippleInput = {listen: listen, VIEW_KEYS: VIEW_KEYS};
})();
