// Drawing a vrdemo world with three.js: the bodies of a scene description (vrdemo/web/scene.py)
// moved by pose frames (vrdemo/web/poses.py), and a websocket client for vrdemo's channel
// (vrdemo/web/channel.py). Shared by the demonstration page and the studio; docs/web.md.
//
//   const view = new WorldView(document.getElementById("view"));
//   view.setScene(description);          // once per world
//   view.applyFrame(decodeFrame(buffer)); // every pose frame
//
// World coordinates are vrdemo's: metres, z up, the table centred on the origin.

import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";

export const SCENE_VERSION = 1;
const FRAME_MAGIC = "VRPF";
const HEADER_BYTES = 24;

/** A binary pose frame as {step, t, links: Float32Array(L*7), particles: Float32Array(P*3),
 *  bytes}; null for a binary message of another kind. `offset` reads the frame that starts
 *  there in a buffer of frames one after another (the studio's replays); `bytes` is its size. */
export function decodeFrame(buffer, offset = 0) {
  if (buffer.byteLength < offset + HEADER_BYTES) return null;
  const head = new DataView(buffer, offset, HEADER_BYTES);
  const magic = String.fromCharCode(...new Uint8Array(buffer, offset, 4));
  if (magic !== FRAME_MAGIC) return null;
  const step = head.getUint32(4, true);
  const t = head.getFloat64(8, true);
  const nLinks = head.getUint32(16, true);
  const nParticles = head.getUint32(20, true);
  const start = offset + HEADER_BYTES;
  const links = new Float32Array(buffer, start, nLinks * 7);
  const particles = new Float32Array(buffer, start + nLinks * 28, nParticles * 3);
  const bytes = HEADER_BYTES + 4 * (nLinks * 7 + nParticles * 3);
  return { step, t, links, particles, bytes };
}

function material(rgba) {
  const [r, g, b, a] = rgba;
  return new THREE.MeshLambertMaterial({
    color: new THREE.Color().setRGB(r, g, b, THREE.SRGBColorSpace), // world files say sRGB
    transparent: a < 1,
    opacity: a,
    depthWrite: a >= 1,
  });
}

/** The three.js geometry of one primitive of a scene description, in its link frame. */
function partMesh(part) {
  let geometry;
  if (part.type === "box") {
    geometry = new THREE.BoxGeometry(...part.size);
  } else if (part.type === "cylinder") {
    // three.js cylinders run along y, Bullet's along z.
    geometry = new THREE.CylinderGeometry(part.radius, part.radius, part.length, 32);
    geometry.rotateX(Math.PI / 2);
  } else if (part.type === "sphere") {
    geometry = new THREE.SphereGeometry(part.radius, 20, 14);
  } else if (part.type === "plane") {
    geometry = new THREE.PlaneGeometry(...part.size);
  } else {
    throw new Error(`unknown part type ${part.type}`);
  }
  const mesh = new THREE.Mesh(geometry, material(part.color));
  if (part.offset) mesh.position.set(...part.offset);
  if (part.quaternion) mesh.quaternion.set(...part.quaternion);
  mesh.name = part.name;
  return mesh;
}

/** A link of the scene: a group of its parts, placed by the link poses of each frame. */
export function bodyGroup(body) {
  const group = new THREE.Group();
  group.name = `${body.model}/${body.link}`;
  group.userData = { model: body.model, link: body.link, class: body.class };
  for (const part of body.parts) group.add(partMesh(part));
  return group;
}

export class WorldView {
  constructor(container, { background = 0xf2f2ee } = {}) {
    THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    container.appendChild(this.renderer.domElement);
    this.canvas = this.renderer.domElement;
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(background);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 20);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(0.0, 1.15, 1.5);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x707070, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.4);
    sun.position.set(0.6, 0.8, 2.5);
    this.scene.add(sun);
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.target.set(0, 0, 0.78);
    this.controls.update();
    this.world = new THREE.Group();
    this.scene.add(this.world);
    this.bodies = [];
    this.clouds = [];
    this.description = null;
    this.frame = null;
    this.stats = { frames: 0, drawn: 0 };
    this._dirty = true;
    this.controls.addEventListener("change", () => (this._dirty = true));
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
    const loop = () => {
      if (this._dirty) this.render();
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  resize() {
    const width = this.container.clientWidth || 640;
    const height = this.container.clientHeight || 480;
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this._dirty = true;
  }

  render() {
    this.renderer.render(this.scene, this.camera);
    this.stats.drawn += 1;
    this._dirty = false;
  }

  /** Replace the drawn world by a scene description's bodies and particle groups. */
  setScene(description) {
    if (description.version !== SCENE_VERSION) {
      throw new Error(`scene version ${description.version}; this page draws ${SCENE_VERSION}`);
    }
    this.world.clear();
    this.description = description;
    this.bodies = description.bodies.map((body) => {
      const group = bodyGroup(body);
      this.world.add(group);
      return group;
    });
    const sphere = new THREE.SphereGeometry(1, 10, 8);
    this.clouds = description.particles.map((group) => {
      const mesh = new THREE.InstancedMesh(sphere, material(group.color), group.count);
      mesh.name = group.group;
      mesh.userData = { group: group.group, radius: group.radius, count: group.count };
      mesh.frustumCulled = false;
      mesh.count = 0; // nothing drawn until a frame places them
      this.world.add(mesh);
      return mesh;
    });
    this._dirty = true;
  }

  /** The three.js group of one link (e.g. "hand", "base"), or undefined. */
  body(model, link = "base") {
    return this.bodies.find((b) => b.userData.model === model && b.userData.link === link);
  }

  /** Move every link and particle to a decoded pose frame. */
  applyFrame(frame) {
    if (!frame || !this.description) return;
    const { links, particles } = frame;
    const n = Math.min(this.bodies.length, links.length / 7);
    for (let i = 0; i < n; i += 1) {
      const o = 7 * i;
      this.bodies[i].position.set(links[o], links[o + 1], links[o + 2]);
      this.bodies[i].quaternion.set(links[o + 3], links[o + 4], links[o + 5], links[o + 6]);
    }
    const matrix = new THREE.Matrix4();
    let offset = 0;
    for (const cloud of this.clouds) {
      const { radius, count } = cloud.userData;
      const available = Math.max(0, Math.min(count, particles.length / 3 - offset));
      for (let i = 0; i < available; i += 1) {
        const o = 3 * (offset + i);
        matrix.makeScale(radius, radius, radius);
        matrix.setPosition(particles[o], particles[o + 1], particles[o + 2]);
        cloud.setMatrixAt(i, matrix);
      }
      cloud.count = available;
      cloud.instanceMatrix.needsUpdate = true;
      offset += count;
    }
    this.frame = frame;
    this.stats.frames += 1;
    this._dirty = true;
  }

  /** Ask for a redraw (after changing objects added to `scene` by the page). */
  invalidate() {
    this._dirty = true;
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
