// Drawing a vrdemo world on a page: WorldView draws it on the page's main thread,
// OffscreenView in a worker (draw.worker.js) so that the page never waits for WebGL; both
// draw with scene.js, and take the same calls. And a websocket client for vrdemo's channel
// (vrdemo/web/channel.py). Shared by the demonstration page and the studio; docs/web.md.
//
//   const view = new WorldView(document.getElementById("view"));
//   view.setScene(description);          // once per world
//   view.applyFrame(decodeFrame(buffer)); // every pose frame
//
//   const view = await createView(element); // a replay: OffscreenView where WebGL has a GPU
//   view.setScene(description);
//   const { times } = await view.setReplay(buffer); // the episode's frames, decoded there
//   view.showFrame(index);               // paused, or:
//   view.play({ from: times[index], since: epochNow() }); // plays on the clock, until
//   view.pause(index);                   // shows that frame
//
// World coordinates are vrdemo's: metres, z up, the table centred on the origin.

import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { Replay, WorldDrawing, decodeFrame, epochNow, playReplay, viewCamera } from "./scene.js";

export { SCENE_VERSION, Replay, decodeFrame, epochNow, frameAt, playedTo } from "./scene.js";

/** Orbit controls around the table for a camera on a canvas (drag to turn, wheel to zoom,
 *  right-drag to pan); `onChange` after each move. */
function orbit(camera, canvas, onChange) {
  const controls = new OrbitControls(camera, canvas);
  controls.target.set(0, 0, 0.78);
  controls.update();
  controls.addEventListener("change", onChange);
  return controls;
}

function containerSize(container) {
  return [container.clientWidth || 640, container.clientHeight || 480];
}

/** A world drawn on the page's main thread: its canvas, camera, controls and three.js scene
 *  are the page's to change (the demonstration page adds a gizmo to `view.scene`). */
export class WorldView {
  constructor(container, { background = 0xf2f2ee, partial = true } = {}) {
    this.container = container;
    this.canvas = document.createElement("canvas");
    container.appendChild(this.canvas);
    this.drawing = new WorldDrawing(this.canvas, { background, partial });
    this.renderer = this.drawing.renderer;
    this.scene = this.drawing.scene;
    this.camera = this.drawing.camera;
    this.controls = orbit(this.camera, this.canvas, () => this.invalidate());
    this.replay = null;
    this.playing = null; // the clock ({from, since}) while the replay plays
    this.frame = null;
    this.stats = { frames: 0, drawn: 0, shown: -1, ticks: 0, drawing: this.drawing.stats };
    this._request = 0; // the pending animation frame's id: at most one draw is asked for
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  get bodies() {
    return this.drawing.bodies;
  }

  get clouds() {
    return this.drawing.clouds;
  }

  get description() {
    return this.drawing.description;
  }

  resize() {
    this.drawing.setSize(...containerSize(this.container));
    this._drawSoon();
  }

  /** Draw now what changed (a frame's moves, the camera; everything after invalidate()). */
  render() {
    if (this._request) cancelAnimationFrame(this._request);
    this._request = 0;
    this.drawing.render();
    this.stats.drawn += 1;
  }

  /** Redraw everything at the next animation frame (once, however often asked): after
   *  changing the scene yourself. Frames, resizes and camera moves ask for what they need. */
  invalidate() {
    this.drawing.invalidateAll();
    this._drawSoon();
  }

  _drawSoon() {
    if (!this._request) this._request = requestAnimationFrame(() => this.render());
  }

  setScene(description) {
    this.drawing.setScene(description);
    this._drawSoon();
  }

  /** The three.js group of one link (e.g. "hand", "base"), or undefined. */
  body(model, link = "base") {
    return this.drawing.body(model, link);
  }

  /** Move every link and particle to a decoded pose frame. */
  applyFrame(frame) {
    if (!this.drawing.applyFrame(frame)) return;
    this.frame = frame;
    this.stats.frames += 1;
    this._drawSoon();
  }

  /** Take an episode's frames (one after another, as the studio serves them); resolves to
   *  their `times` (a Float64Array) once decoded. */
  async setReplay(buffer) {
    this.playing = null;
    this.replay = new Replay(buffer);
    this.stats.shown = -1;
    return { times: this.replay.times };
  }

  /** Show frame `index` of the replay (drawn at the next animation frame). */
  showFrame(index) {
    this.playing = null;
    this._show(index);
  }

  _show(index) {
    this.applyFrame(this.replay.frame(index));
    this.stats.shown = index;
  }

  /** Play the replay on the clock: `from` its instant (s) as of `since` (epochNow()'s ms),
   *  each animation frame drawing the frame the clock has reached, in that animation frame. */
  play(clock) {
    this.playing = clock;
    playReplay(this, requestAnimationFrame, (index) => {
      this._show(index);
      this.render();
    });
  }

  /** Stop playing, and show frame `index` (the one the page's controls show). */
  pause(index) {
    this.showFrame(index);
  }

  /** The drawing buffer as a PNG data URL, once what was asked for is drawn (tests). */
  async snapshot() {
    if (this._request) this.render();
    return this.canvas.toDataURL("image/png");
  }

  /** Where one link is drawn: {position, quaternion}, or null (a promise, as OffscreenView's). */
  async pose(model, link = "base") {
    const body = this.body(model, link);
    return body ? { position: body.position.toArray(), quaternion: body.quaternion.toArray() } : null;
  }
}

/** How this browser's WebGL draws: "none" (no WebGL in a worker: no OffscreenCanvas, or no
 *  WebGL on one), "software" (SwiftShader, llvmpipe: the CPU rasterises, and every frame is
 *  read back for the compositor) or "gpu". */
export function webglKind() {
  if (typeof OffscreenCanvas === "undefined" || typeof Worker === "undefined"
      || !("transferControlToOffscreen" in HTMLCanvasElement.prototype)) return "none";
  let gl = null;
  try {
    gl = new OffscreenCanvas(1, 1).getContext("webgl2");
  } catch {
    return "none";
  }
  if (gl === null) return "none";
  const info = gl.getExtension("WEBGL_debug_renderer_info");
  const renderer = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : "";
  const lose = gl.getExtension("WEBGL_lose_context");
  if (lose) lose.loseContext();
  return /swiftshader|llvmpipe|softpipe|software/i.test(renderer) ? "software" : "gpu";
}

/** A world drawn in a worker (draw.worker.js) into the page's canvas: the page's main thread
 *  only says what to draw (the scene, a replay's frame, the camera, the size) and never waits
 *  for WebGL, whose frames the worker sends to the compositor itself. The camera and its
 *  orbit controls are the page's (they need its events); the worker draws from their pose.
 *  The calls are WorldView's for a replay; `stats.drawn` counts the frames the worker drew,
 *  `stats.shown` the replay frame it drew last. */
export class OffscreenView {
  constructor(container, { background = 0xf2f2ee, partial = true } = {}) {
    this.container = container;
    this.canvas = document.createElement("canvas");
    container.appendChild(this.canvas);
    this.camera = viewCamera();
    this.controls = orbit(this.camera, this.canvas, () => this._sendCamera());
    this.stats = { drawn: 0, shown: -1, ticks: 0 }; // the worker's, as it last said
    this.error = null; // the worker's error, if it failed
    this.onerror = null; // called with it
    this._waiting = new Map(); // request id → resolve
    this._requests = 0;
    this.worker = new Worker(new URL("./draw.worker.js", import.meta.url), { type: "module" });
    this.worker.onmessage = (event) => this._receive(event.data);
    this.worker.onerror = (event) => this._fail(event.message || "the drawing worker failed");
    const offscreen = this.canvas.transferControlToOffscreen();
    // Settles once the worker has its WebGL context (or could not make one, or did not load).
    this.ready = this._ask({ type: "init", canvas: offscreen, background, partial }, [offscreen]);
    this._sendCamera();
    this._resizing = new ResizeObserver(() => this.resize());
    this._resizing.observe(container);
    this.resize();
  }

  _post(message, transfer = []) {
    this.worker.postMessage(message, transfer);
  }

  _ask(message, transfer = []) {
    const id = (this._requests += 1);
    return new Promise((resolve, reject) => {
      this._waiting.set(id, { resolve, reject });
      this._post({ ...message, id }, transfer);
    });
  }

  _receive(message) {
    if (message.type === "drawn") {
      Object.assign(this.stats, message.stats);
    } else if (message.type === "error") {
      this._fail(message.message, message.id);
    } else if (this._waiting.has(message.id)) {
      this._waiting.get(message.id).resolve(message.value);
      this._waiting.delete(message.id);
    }
  }

  _fail(text, id) {
    const error = new Error(`drawing in a worker: ${text}`);
    if (id !== undefined && this._waiting.has(id)) {
      this._waiting.get(id).reject(error);
      this._waiting.delete(id);
      return;
    }
    // The worker itself failed (its script did not load, or it threw outside a request):
    // nothing it was asked will be answered.
    for (const { reject } of this._waiting.values()) reject(error);
    this._waiting.clear();
    this.error = error;
    if (this.onerror) this.onerror(error);
  }

  /** Stop the worker and take its canvas off the page. */
  dispose() {
    this._resizing.disconnect();
    this.worker.terminate();
    this.canvas.remove();
  }

  _sendCamera() {
    const { position, quaternion, fov, near, far } = this.camera;
    this._post({ type: "camera", position: position.toArray(), quaternion: quaternion.toArray(), fov, near, far });
  }

  resize() {
    const [width, height] = containerSize(this.container);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this._post({ type: "size", width, height });
  }

  /** Nothing to do: the worker draws each change as it arrives, at its next animation frame. */
  render() {}

  invalidate() {
    this._post({ type: "draw" });
  }

  setScene(description) {
    this._post({ type: "scene", description });
  }

  /** Hand the worker an episode's frames (the buffer is transferred, not copied: the page
   *  keeps none of it); resolves to their `times` once the worker has decoded them. */
  setReplay(buffer) {
    return this._ask({ type: "replay", buffer }, [buffer]);
  }

  showFrame(index) {
    this._post({ type: "show", index });
  }

  /** Play on the clock: the worker picks each frame itself, at its own animation frames, so
   *  that the replay plays on whatever the page's main thread is doing. */
  play(clock) {
    this._post({ type: "play", clock });
  }

  pause(index) {
    this.showFrame(index);
  }

  /** The worker's drawing buffer as a PNG data URL, once what was asked for is drawn. */
  async snapshot() {
    const blob = await this._ask({ type: "snapshot" });
    return new Promise((resolve) => {
      const reader = new FileReader();
      reader.onload = () => resolve(reader.result);
      reader.readAsDataURL(blob);
    });
  }

  pose(model, link = "base") {
    return this._ask({ type: "pose", model, link });
  }
}

/** The view a replay page wants: `draw` "worker" (OffscreenView) or "main" (WorldView), or
 *  by default the cheaper where it runs. With a GPU, a worker: its frames go to the compositor
 *  without the page's main thread, which never waits for WebGL. With software WebGL, the
 *  page's main thread: every frame is read back for the compositor either way, and from a
 *  worker it is copied once more and composited on its own, which costs more CPU a frame than
 *  the wait saves (docs/performance.md, "Playing"). */
export async function createView(container, { draw = null, ...options } = {}) {
  const kind = webglKind();
  const inWorker = draw === "worker" ? kind !== "none" : draw !== "main" && kind === "gpu";
  if (!inWorker) return new WorldView(container, options);
  const view = new OffscreenView(container, options);
  try {
    await view.ready;
    return view;
  } catch (error) {
    // A browser may give WebGL to the page and not to a worker's OffscreenCanvas (or load
    // no module workers): the page's main thread draws then, on a canvas of its own (the
    // worker's was handed over for good).
    view.dispose();
    const fallback = new WorldView(container, options);
    fallback.fellBack = error.message;
    return fallback;
  }
}

/** A websocket to vrdemo's channel that reconnects: handlers get JSON messages by their
 *  `type` (onMessage), pose frames (onFrame), and the connection's state (onOpen, onClose). */
export function connect(path = "/ws", handlers = {}) {
  const url = new URL(path, window.location.href);
  url.protocol = url.protocol === "https:" ? "wss:" : "ws:";
  let socket = null;
  let closed = false;
  const open = () => {
    socket = new WebSocket(url);
    socket.binaryType = "arraybuffer";
    socket.onopen = () => handlers.onOpen && handlers.onOpen();
    socket.onclose = () => {
      handlers.onClose && handlers.onClose();
      if (!closed) setTimeout(open, 500);
    };
    socket.onmessage = (event) => {
      if (typeof event.data === "string") {
        handlers.onMessage && handlers.onMessage(JSON.parse(event.data));
      } else {
        const frame = decodeFrame(event.data);
        if (frame && handlers.onFrame) handlers.onFrame(frame);
      }
    };
  };
  open();
  return {
    send(message) {
      if (socket && socket.readyState === WebSocket.OPEN) {
        socket.send(JSON.stringify(message));
        return true;
      }
      return false;
    },
    close() {
      closed = true;
      if (socket) socket.close();
    },
    get open() {
      return socket !== null && socket.readyState === WebSocket.OPEN;
    },
  };
}
