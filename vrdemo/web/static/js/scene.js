// Drawing a vrdemo world with three.js, on the page's main thread or in a worker: the bodies of
// a scene description (vrdemo/web/scene.py) moved by pose frames (vrdemo/web/poses.py), and
// an episode's replay (frames one after another, as the studio gets them). world.js draws it
// on the page (WorldView), draw.worker.js in a worker (OffscreenView); docs/web.md.
//
// three.js by its URL, not the import map's "three": a worker has no import map (the page's
// "three" is the same URL, so both are one module).

import * as THREE from "/static/vendor/three/three.module.js";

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
  group.updateMatrixWorld(true);
  group.userData.box = new THREE.Box3().setFromObject(group); // in the link's frame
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

/** The index of the last of `times` (ascending) at or before `seconds` (0 before the first). */
export function frameAt(times, seconds) {
  let low = 0;
  let high = times.length - 1;
  while (low < high) {
    const middle = (low + high + 1) >> 1;
    if (times[middle] <= seconds + 1e-9) low = middle; else high = middle - 1;
  }
  return low;
}

/** The instant a replay playing since `since` (ms of the epoch: the same clock on the page
 *  and in its workers) from its instant `from` (s) has reached at `epochMs`. */
export function playedTo({ from, since }, epochMs) {
  return from + (epochMs - since) / 1000;
}

/** Now on the epoch's clock, from a `performance.now()` or animation-frame time. */
export function epochNow(now = performance.now()) {
  return performance.timeOrigin + now;
}

const NO_PARTICLES = new Float32Array(0);

/** An episode's replay from its frames one after another (the studio's `/frames`): the
 *  frames (views into the buffer, no copy), their times, and for each frame the one whose
 *  particles it shows (particles are logged less often than poses: each frame shows the
 *  latest logged at or before it, -1 for none). */
export class Replay {
  constructor(buffer) {
    this.frames = [];
    for (let offset = 0; offset < buffer.byteLength;) {
      const frame = decodeFrame(buffer, offset);
      if (frame === null) throw new Error("the replay's frames do not decode");
      this.frames.push(frame);
      offset += frame.bytes;
    }
    this.particlesOf = new Int32Array(this.frames.length);
    let latest = -1;
    this.frames.forEach((frame, i) => {
      if (frame.particles.length > 0) latest = i;
      this.particlesOf[i] = latest;
    });
    this.times = Float64Array.from(this.frames, (f) => f.t);
  }

  get length() {
    return this.frames.length;
  }

  /** Frame `index` as a pose frame to draw: its links, and the particles it shows. */
  frame(index) {
    const frame = this.frames[index];
    const cloud = this.particlesOf[index];
    return {
      step: frame.step, t: frame.t, links: frame.links,
      particles: cloud >= 0 ? this.frames[cloud].particles : NO_PARTICLES,
    };
  }
}

/** Play a replay where it is drawn (the page's WorldView, or the worker): at each animation
 *  frame (`requestFrame`), the frame its clock (`play`: playedTo's) has reached is shown
 *  (`show(index)`), when it is not the one shown already, until the last frame or until
 *  `holder.playing` is another clock (a pause, a seek, another episode). `holder.stats` counts
 *  the animation frames (`ticks`); the page's controls follow the same clock on their own. */
export function playReplay(holder, requestFrame, show) {
  const { playing, replay } = holder;
  const tick = (now) => {
    if (holder.playing !== playing) return;
    const index = frameAt(replay.times, playedTo(playing, epochNow(now)));
    holder.stats.ticks += 1;
    if (index !== holder.stats.shown) show(index);
    if (index < replay.length - 1) requestFrame(tick);
    else holder.playing = null;
  };
  requestFrame(tick);
}

// -- Drawing only what changed ------------------------------------------------------------------
// A replay's frame moves the hand, what it holds and some particles; the floor, the table and
// everything at rest are where the last draw left them. So a draw after pose frames only
// redraws the rectangle of the drawing buffer that what moved covered before or covers now
// (the scissor: every body is drawn again, but the rasteriser only fills those pixels; the
// buffer keeps the others, preserveDrawingBuffer), and a frame where nothing moved is not drawn
// at all. The rectangle is conservative: each body's box (its parts' boxes in its link frame)
// and each changed particle's sphere, projected, and two pixels more; a body that reaches
// behind the camera, a new camera, size or scene, or a change a page made to the scene itself
// (invalidateAll) draws everything.

const MARGIN = 2; // pixels around a projected box: rasterisation's rounding, points' minimum size

/** The drawing-buffer rectangle [x0, y0, x1, y1] (GL's: y up) that a world-space box
 *  covers, or null if it reaches behind the camera (then only a full draw is sure). */
function screenRect(box, viewProjection, width, height) {
  const rect = [Infinity, Infinity, -Infinity, -Infinity];
  const corner = new THREE.Vector4();
  for (let i = 0; i < 8; i += 1) {
    corner.set(i & 1 ? box.max.x : box.min.x, i & 2 ? box.max.y : box.min.y, i & 4 ? box.max.z : box.min.z, 1);
    corner.applyMatrix4(viewProjection);
    if (corner.w <= 1e-6) return null;
    const x = ((corner.x / corner.w + 1) / 2) * width;
    const y = ((corner.y / corner.w + 1) / 2) * height;
    rect[0] = Math.min(rect[0], x);
    rect[1] = Math.min(rect[1], y);
    rect[2] = Math.max(rect[2], x);
    rect[3] = Math.max(rect[3], y);
  }
  return rect;
}

function union(a, b) {
  if (a === null || b === null) return null; // everything
  return [Math.min(a[0], b[0]), Math.min(a[1], b[1]), Math.max(a[2], b[2]), Math.max(a[3], b[3])];
}

const NOTHING = [Infinity, Infinity, -Infinity, -Infinity];

/** The box of the particles of `positions` (xyz, `count` of them) that differ from
 *  `before` (`countBefore` of them), at their old and new places, grown by `radius`;
 *  null when none changed. */
function changedParticles(positions, count, before, countBefore, radius) {
  const box = new THREE.Box3();
  const point = new THREE.Vector3();
  let changed = false;
  for (let i = 0; i < Math.max(count, countBefore); i += 1) {
    const o = 3 * i;
    const now = i < count;
    const then = i < countBefore;
    if (now && then && positions[o] === before[o] && positions[o + 1] === before[o + 1]
        && positions[o + 2] === before[o + 2]) continue;
    changed = true;
    if (now) box.expandByPoint(point.fromArray(positions, o));
    if (then) box.expandByPoint(point.fromArray(before, o));
  }
  return changed ? box.expandByScalar(radius) : null;
}

/** The camera a view starts with: z up, from the +y side of the table, looking at its top. */
export function viewCamera() {
  const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 20);
  camera.up.set(0, 0, 1);
  camera.position.set(0.0, 1.15, 1.5);
  camera.lookAt(0, 0, 0.78);
  return camera;
}

/** A world drawn into one canvas (the page's, or an OffscreenCanvas in a worker): the
 *  three.js scene, its camera and renderer, a scene description's bodies and particle groups,
 *  and the pose frames that move them. Who draws when is the caller's (WorldView, the worker). */
export class WorldDrawing {
  /** `partial`: after pose frames, draw only where things moved (false: whole frames). */
  constructor(canvas, { background = 0xf2f2ee, partial = true } = {}) {
    this.partial = partial;
    THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
    // preserveDrawingBuffer: the canvas can be read (screenshots, tests) between draws.
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(1); // one pixel per CSS pixel, not the display's device pixels
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(background);
    this.camera = viewCamera();
    // The lights are in the scene for materials a page adds; the world's own shaders take
    // theirs from them once (the lights never move).
    const sky = new THREE.HemisphereLight(0xffffff, 0x707070, 1.6);
    const sun = new THREE.DirectionalLight(0xffffff, 1.4);
    sun.position.set(0.6, 0.8, 2.5);
    this.scene.add(sky, sun);
    this.uniforms = { ...lightUniforms(sky, sun), halfHeight: { value: 240 } };
    this.world = new THREE.Group();
    this.scene.add(this.world);
    this.palette = null;
    this.bodies = [];
    this.clouds = [];
    this.description = null;
    // What the last draw showed (drawing only what changed): null, or the camera's matrices,
    // each body's pose and rectangle, each cloud's particles.
    this.drawn = null;
    this.stats = { full: 0, partial: 0, unchanged: 0, pixels: 0 }; // draws, and pixels filled
  }

  /** The next draw draws everything (after a page changed the scene itself). */
  invalidateAll() {
    this.drawn = null;
  }

  /** The drawing buffer's size, in CSS pixels (one drawn pixel each). */
  setSize(width, height) {
    this.renderer.setSize(width, height, false);
    this.uniforms.halfHeight.value = this.renderer.getDrawingBufferSize(new THREE.Vector2()).y / 2;
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.drawn = null;
  }

  /** Draw what changed since the last draw (everything, after invalidateAll, a resize, a new
   *  scene or camera); "unchanged" when nothing did (nothing is drawn), else "partial" or
   *  "full". */
  render() {
    this.scene.updateMatrixWorld();
    this.camera.updateMatrixWorld();
    const size = this.renderer.getDrawingBufferSize(new THREE.Vector2());
    const viewProjection = new THREE.Matrix4()
      .multiplyMatrices(this.camera.projectionMatrix, this.camera.matrixWorldInverse);
    const region = this._changed(viewProjection, size);
    const rects = this.bodies.map((body) => {
      const box = body.userData.box.clone().applyMatrix4(body.matrixWorld);
      return screenRect(box, viewProjection, size.x, size.y);
    });
    const shown = {
      viewProjection,
      poses: this.bodies.map((body) => [...body.position.toArray(), ...body.quaternion.toArray()]),
      rects,
      particles: this.clouds.map((cloud) => ({
        positions: cloud.geometry.attributes.position.array.slice(0, 3 * cloud.geometry.drawRange.count),
        count: cloud.geometry.drawRange.count,
      })),
    };
    let how = "full";
    if (region !== null && this.partial) {
      const x0 = Math.max(0, Math.floor(region[0]) - MARGIN);
      const y0 = Math.max(0, Math.floor(region[1]) - MARGIN);
      const x1 = Math.min(size.x, Math.ceil(region[2]) + MARGIN);
      const y1 = Math.min(size.y, Math.ceil(region[3]) + MARGIN);
      if (x1 <= x0 || y1 <= y0) how = "unchanged";
      else if ((x1 - x0) * (y1 - y0) < 0.6 * size.x * size.y) how = [x0, y0, x1 - x0, y1 - y0];
    }
    if (how === "full") {
      this.renderer.render(this.scene, this.camera);
      this.stats.full += 1;
      this.stats.pixels += size.x * size.y;
    } else if (how !== "unchanged") {
      this.renderer.setScissor(...how); // CSS pixels: one drawing-buffer pixel each

      this.renderer.setScissorTest(true);
      this.renderer.render(this.scene, this.camera);
      this.renderer.setScissorTest(false);
      this.stats.partial += 1;
      this.stats.pixels += how[2] * how[3];
      how = "partial";
    } else {
      this.stats.unchanged += 1;
    }
    this.drawn = shown;
    return how;
  }

  /** The rectangle of what changed since the last draw, NOTHING, or null for everything. */
  _changed(viewProjection, size) {
    const drawn = this.drawn;
    if (drawn === null || !drawn.viewProjection.equals(viewProjection)
        || drawn.poses.length !== this.bodies.length) return null;
    let region = NOTHING;
    this.bodies.forEach((body, i) => {
      const pose = drawn.poses[i];
      const { position: p, quaternion: q } = body;
      if (p.x === pose[0] && p.y === pose[1] && p.z === pose[2] && q.x === pose[3]
          && q.y === pose[4] && q.z === pose[5] && q.w === pose[6]) return;
      const box = body.userData.box.clone().applyMatrix4(body.matrixWorld);
      region = union(union(region, drawn.rects[i]), screenRect(box, viewProjection, size.x, size.y));
    });
    this.clouds.forEach((cloud, i) => {
      const before = drawn.particles[i];
      const box = changedParticles(cloud.geometry.attributes.position.array, cloud.geometry.drawRange.count,
        before.positions, before.count, cloud.userData.radius);
      if (box !== null) region = union(region, screenRect(box, viewProjection, size.x, size.y));
    });
    return region;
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
    this.drawn = null;
    this.bodies = description.bodies.map((body) => bodyGroup(body, this.palette));
    this.clouds = description.particles.map((group) => particleCloud(group, this.uniforms));
    if (this.bodies.length || this.clouds.length) this.world.add(...this.bodies, ...this.clouds);
  }

  /** The three.js group of one link (e.g. "hand", "base"), or undefined. */
  body(model, link = "base") {
    return this.bodies.find((b) => b.userData.model === model && b.userData.link === link);
  }

  /** Move every link and particle to a decoded pose frame; false without a scene. */
  applyFrame(frame) {
    if (!frame || !this.description) return false;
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
    return true;
  }
}
