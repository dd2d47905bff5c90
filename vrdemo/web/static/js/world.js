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

// -- Drawing cheaply ---------------------------------------------------------------------------
// The pages must draw 30 frames a second in software WebGL too (SwiftShader on a server or a
// machine without a GPU, where every pixel's shader runs on the CPU beside the physics). So the
// drawing costs little per pixel and nothing per frame that did not change, with everything
// drawn: no antialiasing, one pixel per CSS pixel, no shadows; the bodies lit and colour-encoded
// per vertex, so that a body's pixel only interpolates its colour (their faces are flat or
// finely divided: per pixel would look the same; the sRGB encoding alone, per pixel, doubled
// the cost of a frame, docs/performance.md); each particle group one THREE.Points of sphere
// sprites (one vertex a particle, shaded per pixel as a sphere); one geometry per shape and one
// material per colour; a frame copied into buffers allocated once; and a draw only when a
// frame, a resize or a camera move asks for it.

// The lighting of both shaders: a hemisphere light (sky and ground) and a sun, as three.js's
// MeshLambertMaterial computes them (irradiance times albedo over pi), in world coordinates;
// and the encoding of the canvas's colour space (three.js's default output, sRGB).
const LAMBERT = /* glsl */ `
  uniform vec3 skyIrradiance;
  uniform vec3 groundIrradiance;
  uniform vec3 sunIrradiance;
  uniform vec3 sunDirection;
  vec3 lambert(vec3 albedo, vec3 normal) {
    vec3 sky = mix(groundIrradiance, skyIrradiance, 0.5 * normal.z + 0.5);
    vec3 sun = sunIrradiance * max(dot(normal, sunDirection), 0.0);
    return albedo * (sky + sun) * 0.3183098861837907; // 1 / pi
  }
  vec3 srgb(vec3 linear) {
    vec3 c = clamp(linear, 0.0, 1.0);
    return mix(1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, 12.92 * c, vec3(lessThanEqual(c, vec3(0.0031308))));
  }`;

const BODY_VERTEX = /* glsl */ `
  uniform vec3 color;
  varying vec3 vColor;
  ${LAMBERT}
  void main() {
    vColor = srgb(lambert(color, normalize(mat3(modelMatrix) * normal))); // rigid: no scaling
    gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
  }`;

const BODY_FRAGMENT = /* glsl */ `
  uniform float opacity;
  varying vec3 vColor;
  void main() {
    gl_FragColor = vec4(vColor, opacity);
  }`;

// A particle is a sprite as wide as its sphere at its distance, cut to a disc and shaded with
// the sphere's normal at each pixel (view coordinates turned back to world ones).
const PARTICLE_VERTEX = /* glsl */ `
  uniform float radius;
  uniform float halfHeight; // of the drawing buffer, in pixels
  void main() {
    vec4 eye = modelViewMatrix * vec4(position, 1.0);
    gl_Position = projectionMatrix * eye;
    gl_PointSize = max(1.0, 2.0 * radius * projectionMatrix[1][1] * halfHeight / -eye.z);
  }`;

const PARTICLE_FRAGMENT = /* glsl */ `
  uniform vec3 color;
  uniform float opacity;
  ${LAMBERT}
  void main() {
    vec2 disc = vec2(2.0 * gl_PointCoord.x - 1.0, 1.0 - 2.0 * gl_PointCoord.y);
    float r2 = dot(disc, disc);
    if (r2 > 1.0) discard;
    vec3 normal = vec3(disc, sqrt(1.0 - r2)) * mat3(viewMatrix);
    gl_FragColor = vec4(srgb(lambert(color, normal)), opacity);
  }`;

/** The lights of a view as the shaders' uniforms (shared by every material of the view). */
function lightUniforms(hemisphere, sun) {
  const irradiance = (color, intensity) => color.clone().multiplyScalar(intensity);
  const direction = sun.position.clone().sub(sun.target.position).normalize();
  return {
    skyIrradiance: { value: irradiance(hemisphere.color, hemisphere.intensity) },
    groundIrradiance: { value: irradiance(hemisphere.groundColor, hemisphere.intensity) },
    sunIrradiance: { value: irradiance(sun.color, sun.intensity) },
    sunDirection: { value: direction },
  };
}

function shaded(rgba, shaders, uniforms) {
  const [r, g, b, a] = rgba;
  return new THREE.ShaderMaterial({
    ...shaders,
    uniforms: {
      ...uniforms,
      color: { value: new THREE.Color().setRGB(r, g, b, THREE.SRGBColorSpace) }, // world files say sRGB
      opacity: { value: a },
    },
    transparent: a < 1,
    depthWrite: a >= 1,
  });
}

/** The three.js geometry of one primitive of a scene description, in its part frame. */
function partGeometry(part) {
  if (part.type === "box") return new THREE.BoxGeometry(...part.size);
  if (part.type === "cylinder") {
    // three.js cylinders run along y, Bullet's along z.
    return new THREE.CylinderGeometry(part.radius, part.radius, part.length, 32).rotateX(Math.PI / 2);
  }
  if (part.type === "sphere") return new THREE.SphereGeometry(part.radius, 20, 14);
  if (part.type === "plane") return new THREE.PlaneGeometry(...part.size);
  throw new Error(`unknown part type ${part.type}`);
}

/** Geometries and materials made once each: parts of one shape (the hand's two fingers, a
 *  world's identical bowls) share a geometry, and parts of one colour a material. */
class Palette {
  constructor(uniforms) {
    this.uniforms = uniforms;
    this.geometries = new Map();
    this.materials = new Map();
  }

  geometry(part) {
    const key = JSON.stringify([part.type, part.size, part.radius, part.length]);
    if (!this.geometries.has(key)) this.geometries.set(key, partGeometry(part));
    return this.geometries.get(key);
  }

  material(rgba) {
    const key = rgba.join(",");
    if (!this.materials.has(key)) {
      this.materials.set(key, shaded(rgba, { vertexShader: BODY_VERTEX, fragmentShader: BODY_FRAGMENT }, this.uniforms));
    }
    return this.materials.get(key);
  }

  dispose() {
    for (const item of [...this.geometries.values(), ...this.materials.values()]) item.dispose();
  }
}

/** A link of the scene: a group of its parts, placed by the link poses of each frame. */
export function bodyGroup(body, palette) {
  const group = new THREE.Group();
  group.name = `${body.model}/${body.link}`;
  group.userData = { model: body.model, link: body.link, class: body.class };
  for (const part of body.parts) {
    const mesh = new THREE.Mesh(palette.geometry(part), palette.material(part.color));
    if (part.offset) mesh.position.set(...part.offset);
    if (part.quaternion) mesh.quaternion.set(...part.quaternion);
    mesh.name = part.name;
    group.add(mesh);
  }
  return group;
}

/** A particle group: one THREE.Points of `count` sphere sprites of the group's radius; a
 *  frame sets how many are drawn (`geometry.drawRange.count`) and where. */
function particleCloud(group, uniforms) {
  const geometry = new THREE.BufferGeometry();
  const positions = new THREE.BufferAttribute(new Float32Array(3 * group.count), 3);
  positions.setUsage(THREE.DynamicDrawUsage);
  geometry.setAttribute("position", positions);
  geometry.setDrawRange(0, 0); // nothing drawn until a frame places them
  const material = shaded(group.color, { vertexShader: PARTICLE_VERTEX, fragmentShader: PARTICLE_FRAGMENT },
    { ...uniforms, radius: { value: group.radius } });
  const cloud = new THREE.Points(geometry, material);
  cloud.name = group.group;
  cloud.userData = { group: group.group, radius: group.radius, count: group.count };
  cloud.frustumCulled = false; // its bounds move with every frame
  return cloud;
}

export class WorldView {
  constructor(container, { background = 0xf2f2ee } = {}) {
    THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
    this.container = container;
    // preserveDrawingBuffer: the canvas can be read (screenshots, tests) between draws.
    this.renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(1);
    container.appendChild(this.renderer.domElement);
    this.canvas = this.renderer.domElement;
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(background);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 20);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(0.0, 1.15, 1.5);
    // The lights are in the scene for materials a page adds; the world's own shaders take
    // theirs from them once (the lights never move).
    const sky = new THREE.HemisphereLight(0xffffff, 0x707070, 1.6);
    const sun = new THREE.DirectionalLight(0xffffff, 1.4);
    sun.position.set(0.6, 0.8, 2.5);
    this.scene.add(sky, sun);
    this.uniforms = { ...lightUniforms(sky, sun), halfHeight: { value: 240 } };
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.target.set(0, 0, 0.78);
    this.controls.update();
    this.world = new THREE.Group();
    this.scene.add(this.world);
    this.palette = null;
    this.bodies = [];
    this.clouds = [];
    this.description = null;
    this.frame = null;
    this.stats = { frames: 0, drawn: 0 };
    this._request = 0; // the pending animation frame's id: at most one draw is asked for
    this.controls.addEventListener("change", () => this.invalidate());
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  resize() {
    const width = this.container.clientWidth || 640;
    const height = this.container.clientHeight || 480;
    this.renderer.setSize(width, height, false);
    this.uniforms.halfHeight.value = this.renderer.getDrawingBufferSize(new THREE.Vector2()).y / 2;
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.invalidate();
  }

  /** Draw now (invalidate() draws at the next animation frame, once however often asked). */
  render() {
    if (this._request) cancelAnimationFrame(this._request);
    this._request = 0;
    this.renderer.render(this.scene, this.camera);
    this.stats.drawn += 1;
  }

  /** Ask for a redraw at the next animation frame (after changing the scene yourself). */
  invalidate() {
    if (!this._request) this._request = requestAnimationFrame(() => this.render());
  }

  /** Replace the drawn world by a scene description's bodies and particle groups. */
  setScene(description) {
    if (description.version !== SCENE_VERSION) {
      throw new Error(`scene version ${description.version}; this page draws ${SCENE_VERSION}`);
    }
    this.world.clear();
    for (const cloud of this.clouds) {
      cloud.geometry.dispose();
      cloud.material.dispose();
    }
    if (this.palette) this.palette.dispose();
    this.palette = new Palette(this.uniforms);
    this.description = description;
    this.bodies = description.bodies.map((body) => bodyGroup(body, this.palette));
    this.clouds = description.particles.map((group) => particleCloud(group, this.uniforms));
    if (this.bodies.length || this.clouds.length) this.world.add(...this.bodies, ...this.clouds);
    this.invalidate();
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
    let offset = 0; // the group's first particle in the frame
    for (const cloud of this.clouds) {
      const { count } = cloud.userData;
      const available = Math.max(0, Math.min(count, particles.length / 3 - offset));
      const positions = cloud.geometry.attributes.position;
      const into = positions.array;
      for (let i = 0, from = 3 * offset; i < 3 * available; i += 1) into[i] = particles[from + i];
      positions.clearUpdateRanges();
      positions.addUpdateRange(0, 3 * available);
      positions.needsUpdate = true;
      cloud.geometry.setDrawRange(0, available);
      offset += count;
    }
    this.frame = frame;
    this.stats.frames += 1;
    this.invalidate();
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
