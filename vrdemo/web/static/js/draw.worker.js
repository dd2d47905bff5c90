// The drawing worker of OffscreenView (world.js): it owns the page's canvas (an
// OffscreenCanvas) and draws the world there with scene.js, so that WebGL's work, and the
// wait for it (software WebGL reads each frame back for the compositor), is off the page's
// main thread. The page says what to draw; the worker draws at its own animation frames (at
// most one draw each, of the latest), picks a playing replay's frames from the clock itself,
// and says what it drew ({type: "drawn", stats}).

import { Replay, WorldDrawing, playReplay } from "./scene.js";

const view = {
  drawing: null,
  replay: null,
  playing: null, // the clock ({from, since}) while the replay plays
  stats: { drawn: 0, shown: -1, ticks: 0 },
};
let request = 0; // the pending animation frame of a draw asked for

function draw() {
  request = 0;
  view.drawing.render();
  view.stats.drawn += 1;
  view.stats.drawing = view.drawing.stats;
  self.postMessage({ type: "drawn", stats: view.stats });
}

/** Draw at the next animation frame (once, however often asked). */
function invalidate() {
  if (!request) request = self.requestAnimationFrame(draw);
}

function show(index) {
  if (!view.replay || index < 0 || index >= view.replay.length) return;
  view.drawing.applyFrame(view.replay.frame(index));
  view.stats.shown = index;
}

const handlers = {
  init({ canvas, background, partial }) {
    view.drawing = new WorldDrawing(canvas, { background, partial });
  },
  size({ width, height }) {
    view.drawing.setSize(width, height);
    invalidate();
  },
  camera({ position, quaternion, fov, near, far }) {
    const { camera } = view.drawing;
    camera.position.fromArray(position);
    camera.quaternion.fromArray(quaternion);
    Object.assign(camera, { fov, near, far });
    camera.updateProjectionMatrix();
    invalidate();
  },
  draw() {
    view.drawing.invalidateAll();
    invalidate();
  },
  scene({ description }) {
    view.drawing.setScene(description);
    view.replay = view.playing = null;
    view.stats.shown = -1;
    invalidate();
  },
  replay({ buffer }) {
    view.replay = new Replay(buffer);
    view.playing = null;
    view.stats.shown = -1;
    const times = view.replay.times.slice();
    return { value: { times }, transfer: [times.buffer] };
  },
  show({ index }) {
    view.playing = null;
    show(index);
    invalidate();
  },
  play({ clock }) {
    if (!view.replay) return;
    view.playing = clock;
    // A frame is drawn in the animation frame that chose it (the draw asked for is folded in).
    playReplay(view, (tick) => self.requestAnimationFrame(tick), (index) => {
      show(index);
      if (request) self.cancelAnimationFrame(request);
      draw();
    });
  },
  async snapshot() {
    if (request) {
      self.cancelAnimationFrame(request);
      draw();
    }
    return { value: await view.drawing.renderer.domElement.convertToBlob({ type: "image/png" }) };
  },
  pose({ model, link }) {
    const body = view.drawing.body(model, link);
    return { value: body ? { position: body.position.toArray(), quaternion: body.quaternion.toArray() } : null };
  },
};

self.onmessage = async (event) => {
  const message = event.data;
  try {
    const answer = await handlers[message.type](message);
    if (message.id !== undefined) {
      self.postMessage({ type: "answer", id: message.id, value: answer && answer.value },
        (answer && answer.transfer) || []);
    }
  } catch (error) {
    self.postMessage({ type: "error", id: message.id, message: String(error.message || error) });
  }
};
