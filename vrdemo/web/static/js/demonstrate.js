// The demonstration page (vrdemo demonstrate --device browser; vrdemo/devices/browser.py says
// what it sends). The world is drawn live; the hand's target is a translucent palm with a
// gizmo to drag (t switches moving and turning it); the keys are the PyBullet window's.

import * as THREE from "three";
import { TransformControls } from "three/addons/controls/TransformControls.js";
import { WorldView, connect } from "/static/js/world.js";

const MOTION_KEYS = new Set([
  "ArrowLeft", "ArrowRight", "ArrowUp", "ArrowDown", "a", "z",
  "i", "k", "j", "l", "u", "o", "Shift", "Control",
]);
const PRESS_KEYS = new Set(["Enter", "Backspace", "r", "Escape", " "]);
const SEND_EVERY_MS = 33; // gizmo drags are sent at most 30 times a second

const element = (id) => document.getElementById(id);
const view = new WorldView(element("view"));
// From the -y side of the table, as the PyBullet window looks: the arrow keys move the hand
// as they point (right: +x, up: +y, away from you).
view.camera.position.set(0.0, -1.0, 1.45);
view.controls.target.set(0.0, 0.08, 0.9);
view.controls.update();
const state = { status: null, scene: null, dragging: false, lastDrag: 0, held: new Set(),
                sent: 0, connected: false, shown: false };

// The target: a translucent palm that the gizmo moves.
const ghost = new THREE.Group();
ghost.visible = false;
view.scene.add(ghost);
const gizmo = new TransformControls(view.camera, view.canvas);
gizmo.setSpace("world");
gizmo.setSize(0.8);
gizmo.attach(ghost);
view.scene.add(gizmo.getHelper());
gizmo.addEventListener("dragging-changed", (event) => {
  state.dragging = event.value;
  view.controls.enabled = !event.value;
  state.lastDrag = performance.now();
});
gizmo.addEventListener("change", () => view.invalidate());
gizmo.addEventListener("objectChange", () => {
  state.lastDrag = performance.now();
  if (performance.now() - state.sent < SEND_EVERY_MS) return;
  sendTarget();
});

function sendTarget() {
  state.sent = performance.now();
  socket.send({
    type: "target",
    position: ghost.position.toArray(),
    quaternion: ghost.quaternion.toArray(),
    stamp: Date.now(),
  });
}

function buildGhost(description) {
  ghost.clear();
  const palm = description.bodies.find((b) => b.model === "hand" && b.link === "base");
  if (!palm) return;
  for (const part of palm.parts) {
    const geometry = new THREE.BoxGeometry(...part.size);
    const material = new THREE.MeshBasicMaterial({ color: 0x3355ff, transparent: true,
                                                   opacity: 0.35, depthWrite: false });
    ghost.add(new THREE.Mesh(geometry, material));
  }
  ghost.visible = true;
}

function showStatus(status) {
  state.status = status;
  const limit = status.max_seconds ? ` / ${status.max_seconds.toFixed(0)}` : "";
  const grip = status.grip >= 0.5 ? "closed" : "open";
  const holding = status.holding ? `, holding ${status.holding}` : "";
  const note = status.state === "running" ? "" : `  [${status.state}]`;
  element("clock").textContent =
    `take ${status.take}   t = ${status.t.toFixed(1)}${limit} s   ` +
    `${status.realtime_factor.toFixed(2)}x real time   grip ${grip}${holding}${note}`;
  element("grip").textContent = `grip: ${grip}`;
  // The gizmo shows the commanded target, unless the person is dragging it.
  if (!state.dragging && performance.now() - state.lastDrag > 300) {
    ghost.position.fromArray(status.target.position);
    ghost.quaternion.fromArray(status.target.quaternion);
    view.invalidate();
  }
}

const socket = connect("/ws", {
  onOpen: () => {
    state.connected = true;
    state.shown = false; // the device waits for a page that reconnects to draw its world again
    element("connection").textContent = "connected";
    document.body.classList.remove("paused");
  },
  onClose: () => {
    state.connected = false;
    element("connection").textContent = "disconnected: the take is paused; reconnecting…";
    document.body.classList.add("paused");
  },
  onMessage: (message) => {
    if (message.type === "scene") {
      state.scene = message.scene;
      state.shown = false;
      view.setScene(message.scene);
      buildGhost(message.scene);
      element("instruction").textContent = message.scene.instruction;
      element("help").textContent = (message.help || []).join("\n") + "\nt: move / turn the gizmo";
      element("message").textContent = "";
    } else if (message.type === "status") {
      showStatus(message);
    } else if (message.type === "ended") {
      element("message").textContent = `take ${message.outcome}`;
    } else if (message.type === "closed") {
      element("message").textContent = "the session has ended";
    }
  },
  onFrame: (frame) => {
    view.applyFrame(frame);
    if (state.scene && !state.shown) tellShown();
  },
});

// The take's clock starts once the person sees its world: the first frame of a scene is
// drawn at the view's next draw, and the device waits for this word of it.
function tellShown() {
  state.shown = true;
  const drawn = view.stats.drawn;
  const check = () => {
    if (view.stats.drawn > drawn) socket.send({ type: "shown" });
    else requestAnimationFrame(check);
  };
  requestAnimationFrame(check);
}

function keyName(event) {
  return event.key.length === 1 ? event.key.toLowerCase() : event.key;
}

function sendHeld() {
  socket.send({ type: "keys", held: [...state.held], stamp: Date.now() });
}

window.addEventListener("keydown", (event) => {
  const key = keyName(event);
  if (key === "t" && !event.repeat) {
    gizmo.setMode(gizmo.getMode() === "translate" ? "rotate" : "translate");
    element("mode").textContent = `gizmo: ${gizmo.getMode() === "translate" ? "move" : "turn"}`;
    return;
  }
  if (PRESS_KEYS.has(key)) {
    event.preventDefault();
    if (!event.repeat) socket.send({ type: "press", key, stamp: Date.now() });
  } else if (MOTION_KEYS.has(key)) {
    event.preventDefault();
    if (!state.held.has(key)) {
      state.held.add(key);
      sendHeld();
    }
  }
});
window.addEventListener("keyup", (event) => {
  const key = keyName(event);
  if (state.held.delete(key)) sendHeld();
});
window.addEventListener("blur", () => {
  if (state.held.size) {
    state.held.clear();
    sendHeld();
  }
});

element("grip").addEventListener("click", () => {
  const closed = state.status && state.status.grip >= 0.5;
  socket.send({ type: "grip", value: closed ? 0 : 1 });
});
element("mode").addEventListener("click", () => {
  window.dispatchEvent(new KeyboardEvent("keydown", { key: "t" }));
});
for (const event of ["save", "discard", "restart", "quit"]) {
  element(event).addEventListener("click", () => socket.send({ type: "event", event }));
}

window.vrdemo = { view, socket, state, ghost, gizmo, sendTarget };
