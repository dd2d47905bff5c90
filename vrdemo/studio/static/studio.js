// vrdemo studio: the episodes of a dataset, an episode's replay and event timeline, a query
// console whose answers open their explanations, and the paper's figures. The JSON API is
// vrdemo/studio/app.py's; the 3D view is the web core's WorldView (vrdemo/web/static/js).

import { createView, epochNow, frameAt, playedTo } from "/static/js/world.js";

const $ = (id) => document.getElementById(id);
// Where the replay is drawn: createView's choice (a worker where WebGL has a GPU, the page's
// main thread where it is software), or `?draw=worker` / `?draw=main` (the tests compare the
// two); `?redraw=full` draws whole frames (the bench's peer), not only what moved.
const options = new URLSearchParams(window.location.search);
const view = await createView($("view"), { draw: options.get("draw"), partial: options.get("redraw") !== "full" });
view.onerror = (error) => setStatus(`error: ${error.message}`);
if (view.fellBack) console.warn(`the replay is drawn on the page: ${view.fellBack}`);
const state = {
  episodes: [], // /api/episodes
  selected: null, // the selected episode's key
  replay: null, // {key, times, duration}: the frames themselves are the view's
  frame: 0,
  playing: false,
  events: [],
  marked: new Set(), // event IRIs the open explanation names
  rules: [],
  answers: null,
  explanation: null,
};
const stats = { selectedAt: 0, firstFrameMs: null, played: 0, playStarted: 0, fps: 0 };
window.studio = { view, state, stats, select, seek, seekTime, play, pause, runQuery, explain };

// -- the API ---------------------------------------------------------------------------------
async function api(path, body) {
  const options = body === undefined ? {} : {
    method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body),
  };
  const response = await fetch(path, options);
  if (!response.ok) {
    const detail = await response.json().catch(() => ({ detail: response.statusText }));
    throw new Error(detail.detail || response.statusText);
  }
  return response;
}

function setStatus(text) {
  $("status").textContent = text;
}

function element(tag, attributes = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attributes)) {
    if (key === "class") node.className = value;
    else if (key.startsWith("on")) node.addEventListener(key.slice(2), value);
    else node.setAttribute(key, value);
  }
  for (const child of children) {
    if (child !== null && child !== undefined) node.append(child);
  }
  return node;
}

// -- episodes --------------------------------------------------------------------------------
async function loadEpisodes() {
  state.episodes = await (await api("/api/episodes")).json();
  const scenarios = [...new Set(state.episodes.map((e) => e.scenario))].sort();
  for (const scenario of scenarios) {
    $("filter-scenario").append(element("option", { value: scenario }, scenario));
  }
  $("dataset").textContent = `${state.episodes.length} episodes`;
  renderEpisodes();
}

function outcomeText(episode) {
  const fields = Object.entries(episode.outcome || {})
    .filter(([key]) => key !== "success")
    .map(([key, value]) => `${key}: ${typeof value === "object" ? JSON.stringify(value) : value}`);
  return fields.join("\n");
}

function renderEpisodes() {
  const scenario = $("filter-scenario").value;
  const outcome = $("filter-outcome").value;
  const words = $("filter-text").value.toLowerCase().split(/\s+/).filter(Boolean);
  const body = $("episode-table").querySelector("tbody");
  body.replaceChildren();
  for (const episode of state.episodes) {
    if (scenario && episode.scenario !== scenario) continue;
    if (outcome && String(episode.success) !== outcome) continue;
    const text = [episode.key, episode.demonstrator, episode.instruction, outcomeText(episode)]
      .join(" ").toLowerCase();
    if (!words.every((w) => text.includes(w))) continue;
    const mark = episode.success === true ? element("span", { class: "ok" }, "✓ ok")
      : episode.success === false ? element("span", { class: "bad" }, "✗ failed")
      : element("span", { class: "note" }, "?");
    const why = episode.why
      ? element("button", {
        class: "why", title: "why did it fail?",
        onclick: (event) => { event.stopPropagation(); explain(episode.why.rules, episode.why.goal); },
      }, "why")
      : null;
    const row = element("tr", {
      "data-key": episode.key, title: outcomeText(episode), onclick: () => select(episode.key),
    },
    element("td", {}, episode.key),
    element("td", { title: episode.demonstrator }, episode.demonstrator.split(" ")[0]),
    element("td", {}, mark, why),
    element("td", {}, episode.seconds ? episode.seconds.toFixed(1) : ""));
    if (episode.key === state.selected) row.classList.add("selected");
    body.append(row);
  }
}

// -- the replay ------------------------------------------------------------------------------
async function select(key, { seconds = 0 } = {}) {
  if (state.selected === key && state.replay) {
    seekTime(seconds);
    return;
  }
  pause();
  stats.selectedAt = performance.now();
  stats.firstFrameMs = null;
  state.selected = key;
  setStatus(`loading ${key}…`);
  for (const row of document.querySelectorAll("#episode-table tr")) {
    row.classList.toggle("selected", row.dataset.key === key);
  }
  const base = `/api/episodes/${key}`;
  let scene, times, events;
  try {
    const [sceneResponse, framesResponse, eventsResponse] = await Promise.all([
      api(`${base}/scene`), api(`${base}/frames`), api(`${base}/events`),
    ]);
    [scene, events] = await Promise.all([sceneResponse.json(), eventsResponse.json()]);
    const buffer = await framesResponse.arrayBuffer();
    if (state.selected !== key) return; // another episode was chosen meanwhile
    view.setScene(scene.scene);
    ({ times } = await view.setReplay(buffer)); // decoded where it is drawn
  } catch (error) {
    if (state.selected === key) setStatus(`error: ${error.message || error}`);
    return;
  }
  if (state.selected !== key) return;
  state.replay = { key, times, duration: times[times.length - 1] || 0 };
  const world = scene.world === "recorded" ? "" : ` (drawn in ${scene.world}: not recorded)`;
  state.events = events;
  $("slider").max = String(Math.max(0, times.length - 1));
  $("slider").disabled = $("play").disabled = times.length === 0;
  renderTimeline();
  const drawn = view.stats.drawn;
  seekTime(seconds);
  const waitForDraw = () => {
    if (view.stats.drawn > drawn) {
      stats.firstFrameMs = performance.now() - stats.selectedAt;
      setStatus(`${key}: ${times.length} frames, first drawn in `
        + `${stats.firstFrameMs.toFixed(0)} ms${world}`);
    } else {
      requestAnimationFrame(waitForDraw);
    }
  };
  requestAnimationFrame(waitForDraw);
}

/** Show frame `index`: the view draws it, the slider, the clock and the timeline's cursor
 *  show its instant. Playing stops (the slider, a click in the timeline, a chip). */
function seek(index) {
  const replay = state.replay;
  if (!replay || replay.times.length === 0) return;
  const i = Math.max(0, Math.min(replay.times.length - 1, Math.round(index)));
  if (state.playing) pause();
  view.showFrame(i);
  showControls(i);
}

function showControls(i) {
  const replay = state.replay;
  const t = replay.times[i];
  state.frame = i;
  $("slider").value = String(i);
  $("clock").textContent = `t = ${t.toFixed(2)} s / ${replay.duration.toFixed(2)} s`;
  moveCursor(t);
}

function seekTime(seconds) {
  if (state.replay) seek(frameAt(state.replay.times, seconds));
}

// Playing: the view draws each frame the clock has reached (in a worker, at its own animation
// frames, whatever this thread is doing), and the page's controls follow the same clock at
// the page's animation frames: both pick the frame of the same instant. A browser that
// cannot keep up skips frames and never slows the replay down.
function play() {
  const replay = state.replay;
  if (!replay || state.playing) return;
  if (state.frame >= replay.times.length - 1) seek(0);
  state.playing = true;
  $("play").textContent = "⏸";
  const clock = { from: replay.times[state.frame], since: epochNow() };
  view.play(clock);
  stats.played = 0;
  stats.playStarted = performance.now();
  const tick = (now) => {
    if (!state.playing || state.replay !== replay) return;
    const target = frameAt(replay.times, playedTo(clock, epochNow(now)));
    if (target !== state.frame) {
      showControls(target);
      stats.played += 1;
      stats.fps = (1000 * stats.played) / Math.max(1, now - stats.playStarted);
    }
    if (target >= replay.times.length - 1) pause();
    else requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
}

function pause() {
  if (state.playing) view.pause(state.frame); // the frame the controls show
  state.playing = false;
  $("play").textContent = "▶";
}

// -- the timeline ----------------------------------------------------------------------------
const LANE = 13;
const LABELS = 150;
const SVG = "http://www.w3.org/2000/svg";

function svg(tag, attributes = {}) {
  const node = document.createElementNS(SVG, tag);
  for (const [key, value] of Object.entries(attributes)) node.setAttribute(key, value);
  return node;
}

function laneColour(i) {
  return `hsl(${(i * 67) % 360} 55% 55%)`;
}

// The cursor is an element of its own above the timeline, moved by a transform: the browser
// moves its layer without painting the timeline again (30 times a second while playing).
let cursorScale = null; // {span, width} of the drawn timeline

function renderTimeline() {
  const root = $("timeline-svg");
  root.replaceChildren();
  const replay = state.replay;
  if (!replay) return;
  const width = Math.max(300, $("timeline").clientWidth);
  const span = Math.max(replay.duration, ...state.events.map((e) => e.end), 1e-3);
  const x = (t) => LABELS + ((width - LABELS - 8) * t) / span;
  // One band per class; within it, events that overlap go to rows of their own.
  const classes = [...new Set(state.events.map((e) => e.class))];
  const rows = []; // per class: the end of the last event of each of its rows
  const placed = state.events.map((event) => {
    const band = classes.indexOf(event.class);
    rows[band] = rows[band] || [];
    let row = rows[band].findIndex((end) => end <= event.start);
    if (row < 0) row = rows[band].push(0) - 1;
    rows[band][row] = event.end;
    return { event, band, row };
  });
  const top = [];
  let height = 0;
  classes.forEach((name, band) => {
    top[band] = height;
    const label = svg("text", { x: 4, y: height + 11, class: "lane-label" });
    label.textContent = name.replace(/^.*:/, "");
    root.append(label);
    height += LANE * rows[band].length + 4;
  });
  root.setAttribute("width", width);
  root.setAttribute("height", height + 4);
  for (const { event, band, row } of placed) {
    const bar = svg("rect", {
      x: x(event.start), y: top[band] + LANE * row + 2, height: LANE - 4, rx: 3,
      width: Math.max(2, x(event.end) - x(event.start)), fill: laneColour(band),
      class: state.marked.has(event.iri) ? "event marked" : "event", "data-iri": event.iri,
    });
    const title = svg("title");
    title.textContent = `${event.name}\n${event.objects.join(", ")}\n`
      + `${event.start.toFixed(2)}–${event.end.toFixed(2)} s`;
    bar.append(title);
    bar.addEventListener("click", () => { pause(); seekTime(event.start); });
    root.append(bar);
  }
  cursorScale = { span, width };
  $("timeline-cursor").style.height = `${height + 4}px`;
  $("timeline-cursor").hidden = false;
  moveCursor(replay.times[state.frame] || 0);
}

function moveCursor(seconds) {
  if (!cursorScale) return;
  const { span, width } = cursorScale;
  const at = LABELS + ((width - LABELS - 8) * seconds) / span;
  $("timeline-cursor").style.transform = `translateX(${at.toFixed(1)}px)`;
}

// -- the console -----------------------------------------------------------------------------
async function loadRules() {
  state.rules = (await (await api("/api/rules")).json()).files;
  const box = $("rule-files");
  // The first scenario's rule file to begin with (it includes what it needs).
  const first = state.episodes.length ? `${state.episodes[0].scenario}.dl` : state.rules[0];
  for (const name of state.rules) {
    const input = element("input", { type: "checkbox", value: name });
    input.checked = name === first;
    box.append(element("label", {}, input, ` ${name}`));
  }
  if (!box.querySelector("input:checked") && box.querySelector("input")) {
    box.querySelector("input").checked = true;
  }
}

function chosenRules() {
  return [...$("rule-files").querySelectorAll("input:checked")].map((input) => input.value);
}

async function runQuery() {
  const goal = $("goal").value.trim();
  if (!goal) return;
  const rules = chosenRules();
  $("query-note").textContent = "running…";
  $("query-error").hidden = true;
  const started = performance.now();
  let result;
  try {
    result = await (await api("/api/query", { rules, goal })).json();
  } catch (error) {
    result = { error: { text: String(error.message || error) } };
  }
  const head = $("answers").querySelector("thead");
  const body = $("answers").querySelector("tbody");
  head.replaceChildren();
  body.replaceChildren();
  state.answers = result;
  if (result.error) {
    $("query-error").textContent = result.error.text;
    $("query-error").hidden = false;
    $("query-note").textContent = "";
    return;
  }
  const n = result.answers.length;
  $("query-note").textContent = `${n} answer${n === 1 ? "" : "s"} in `
    + `${((performance.now() - started) / 1000).toFixed(2)} s`;
  head.append(element("tr", {}, ...result.columns.map((c) => element("th", {}, c)),
    element("th", {}, "")));
  if (n === 0) {
    body.append(element("tr", {}, element("td", { colspan: result.columns.length + 1 },
      "false (no answer) ", element("button", {
        class: "why", onclick: () => explain(rules, goal) }, "why not?"))));
  }
  result.answers.forEach((answer, i) => {
    const row = element("tr", {
      "data-answer": i,
      title: answer.episode ? `select ${answer.episode}` : "",
      onclick: () => {
        for (const r of body.querySelectorAll("tr")) r.classList.toggle("selected", r === row);
        if (answer.episode) select(answer.episode);
      },
    }, ...result.columns.map((c) => element("td", {}, answer.text[c])),
    element("td", {}, element("button", {
      class: "why", title: `explain ${answer.instance}`,
      onclick: (event) => { event.stopPropagation(); explain(rules, answer.instance); },
    }, "why")));
    body.append(row);
  });
}

// -- explanations ----------------------------------------------------------------------------
async function explain(rules, goal) {
  showTab("explanation");
  const box = $("explanation");
  box.replaceChildren(element("p", { class: "note" }, `explaining ${goal}…`));
  let data;
  try {
    data = await (await api("/api/explain", { rules, goal })).json();
  } catch (error) {
    data = { error: { text: String(error.message || error) } };
  }
  state.explanation = data;
  box.replaceChildren();
  if (data.error) {
    box.append(element("pre", { class: "error" }, data.error.text));
    return;
  }
  state.marked = new Set(Object.keys(data.entities).filter((iri) => "start" in data.entities[iri]));
  renderTimeline();
  box.append(element("div", { class: "goal" }, `?- ${data.query}`));
  if (data.holds) {
    const n = data.answers.length;
    box.append(element("div", { class: "verdict ok" },
      `holds: ${n} answer${n === 1 ? "" : "s"}${data.more ? " (and more)" : ""}`));
    data.proofs.forEach((proof) => box.append(proofNode(proof, data, true)));
  } else {
    box.append(element("div", { class: "verdict bad" }, "does not hold"));
    if (data.path.length) box.append(culpritNode(data));
    if (data.failure) box.append(failureNode(data.failure, data, true));
  }
  // An explanation of one episode selects it.
  const episodes = Object.values(data.episodes || {});
  if (episodes.length === 1 && episodes[0] !== state.selected) select(episodes[0]);
}

function where(place) {
  return place && !place.file.startsWith("<")
    ? element("span", { class: "where" }, `${place.file.replace(/^.*\//, "")}:${place.line}`)
    : null;
}

/** Chips that jump to a moment: the events a node names, the intervals it compared, the
 *  instants a computed predicate was asked about. */
function moments(node, data) {
  const chips = [];
  const episodeOf = (iri) => (data.episodes || {})[iri];
  for (const iri of node.iris || []) {
    const entity = data.entities[iri];
    // Events (and their instants); not the episode itself, which every goal names.
    if (!entity || entity.start === undefined || episodeOf(iri)) continue;
    const key = episodeOf(entity.episode) || episodeOf(iri);
    if (!key) continue;
    chips.push(chip(`${entity.name.replace(/^.*?_(?=[A-Z])/, "")} ${entity.start.toFixed(2)}`
      + `–${entity.end.toFixed(2)} s`, key, entity.start, iri));
  }
  const detail = node.detail || {};
  const args = detail.arguments || {};
  const episode = Object.values(args).map(episodeOf).find(Boolean)
    || (node.iris || []).map(episodeOf).find(Boolean);
  for (const [name, value] of Object.entries(args)) {
    if (/^(T|Start|End|Time)$/.test(name) && typeof value === "number" && episode) {
      chips.push(chip(`${name} = ${value.toFixed(2)} s`, episode, value));
    }
  }
  return chips;
}

function chip(text, key, seconds, iri) {
  return element("button", {
    class: "chip", title: iri ? `${iri}: go to its start` : "go to this instant",
    onclick: (event) => {
      event.preventDefault();
      event.stopPropagation();
      pause();
      select(key, { seconds });
    },
  }, `▸ ${text}`);
}

function info(node) {
  const detail = node.detail || {};
  if (node.how === "foreign" && detail.returned) {
    const values = Object.entries(detail.returned).map(([k, v]) => `${k} = ${JSON.stringify(v)}`);
    return `computed: ${values.join(", ")}`;
  }
  if (node.how === "allen" && detail.intervals && detail.intervals[0] && detail.intervals[1]) {
    const [a, b] = detail.intervals;
    return `[${a[0].toFixed(2)}, ${a[1].toFixed(2)}] and [${b[0].toFixed(2)}, `
      + `${b[1].toFixed(2)}]: ${(detail.holds || []).join(" / ") || "none"}`;
  }
  if (detail.values) return `${detail.values[0]} vs ${detail.values[1]}`;
  if (node.how === "aggregate") return `${detail.solutions} solutions`;
  return "";
}

function summaryOf(node, data, mark) {
  const text = info(node);
  return element("summary", {},
    mark ? `${mark} ` : "",
    element("span", { class: "goal" }, node.goal),
    text ? element("span", { class: "info" }, text) : null,
    where(node.clause || node.at), ...moments(node, data));
}

const QUIET = /^(true|==|\\==|=|\\=|@<|@>|@=<|@>=|var|nonvar)$/;

function shownChildren(node) {
  const out = [];
  for (const child of node.children || []) {
    if (["and", "or", "if"].includes(child.how)) out.push(...shownChildren(child));
    else if (!(child.how === "builtin" && QUIET.test(child.goal.split("(")[0]))) out.push(child);
  }
  return out;
}

function proofNode(node, data, open = false) {
  const children = shownChildren(node);
  const failure = node.detail && node.detail.failure;
  if (!children.length && !failure) {
    return element("div", { class: "leaf" }, "✓ ", element("span", { class: "goal" }, node.goal),
      info(node) ? element("span", { class: "info" }, info(node)) : null,
      where(node.clause || node.at), ...moments(node, data));
  }
  const box = element("details", {}, summaryOf(node, data, "✓"));
  box.open = open;
  for (const child of children) box.append(proofNode(child, data));
  if (failure) box.append(failureNode(failure, data));
  return box;
}

function culpritNode(data) {
  const stop = data.path[data.path.length - 1];
  const owners = data.path.map((s) => s.owner).filter(Boolean).reverse();
  const bindings = Object.entries(stop.bindings).map(([k, v]) => `${k} = ${v}`).join(", ");
  return element("div", { class: "culprit" },
    element("div", {}, "It fails at ", element("span", { class: "goal" }, stop.goal),
      where(stop.at), ...moments(stop, data)),
    owners.length ? element("div", { class: "note" }, `in ${owners.join(" < ")}`) : null,
    bindings ? element("div", { class: "bindings" }, `with ${bindings}`) : null);
}

function failureNode(node, data, open = false) {
  const box = element("details", { class: "fail" }, summaryOf(node, data, "✗"));
  box.open = open;
  const detail = node.detail || {};
  for (const body of node.bodies || []) {
    const attempts = `${body.attempts} attempt${body.attempts === 1 ? "" : "s"}`;
    const clause = body.clause ? `clause ${body.clause.file.replace(/^.*\//, "")}:${body.clause.line}: ` : "";
    const part = element("details", {}, element("summary", {},
      `${clause}stopped at goal ${body.furthest + 1} of ${body.goals} (${attempts})`));
    part.open = open || body === node.bodies[0];
    body.stops.forEach((stop, k) => {
      const bindings = Object.entries(stop.bindings).map(([a, v]) => `${a} = ${v}`).join(", ");
      if (bindings) part.append(element("div", { class: "bindings" }, `with ${bindings}`));
      if (k === 0) for (const before of stop.before) part.append(proofNode(before, data));
      part.append(stop.why ? failureNode({ ...stop.why, goal: stop.goal, at: stop.at }, data, k === 0)
        : element("div", { class: "leaf fail" }, "✗ ", element("span", { class: "goal" }, stop.goal)));
    });
    box.append(part);
  }
  if (node.unmatched) {
    box.append(element("div", { class: "leaf note" },
      `${node.unmatched} clause${node.unmatched === 1 ? "" : "s"}: the head does not match`));
  }
  if (detail.proof) {
    box.append(element("div", { class: "note leaf" }, "fails because this holds:"));
    box.append(proofNode(detail.proof, data, true));
  }
  for (const key of ["condition", "then", "else", "failure", "counterexample"]) {
    const part = detail[key];
    if (!part || typeof part !== "object" || !part.how) continue;
    box.append(element("div", { class: "note leaf" }, key === "failure" ? "its goal:" : `${key}:`));
    box.append(part.bodies !== undefined ? failureNode(part, data, true) : proofNode(part, data, true));
  }
  for (const branch of detail.branches || []) box.append(failureNode(branch, data));
  if (detail.returned && Array.isArray(detail.returned)) {
    box.append(element("div", { class: "leaf info" }, `computed: ${JSON.stringify(detail.returned)}`));
  }
  return box;
}

// -- figures and tabs ------------------------------------------------------------------------
function showTab(name) {
  for (const button of document.querySelectorAll(".tabs button")) {
    button.classList.toggle("active", button.dataset.tab === name);
  }
  for (const tab of document.querySelectorAll(".tab")) {
    tab.classList.toggle("active", tab.id === `tab-${name}`);
  }
}

async function showFigure(kind) {
  const note = $("figure-note");
  let query = "";
  if (kind === "sauce") {
    const pizza = state.selected && state.selected.startsWith("pizza/") ? state.selected
      : (state.episodes.find((e) => e.scenario === "pizza") || {}).key;
    if (!pizza) { note.textContent = "no pizza episode"; return; }
    query = `?episode=${encodeURIComponent(pizza)}`;
  }
  note.textContent = "drawing…";
  try {
    const blob = await (await api(`/api/figures/${kind}.png${query}`)).blob();
    $("figure").src = URL.createObjectURL(blob);
    note.textContent = query ? decodeURIComponent(query.slice(9)) : "";
  } catch (error) {
    note.textContent = String(error.message || error);
  }
}

// -- wiring ----------------------------------------------------------------------------------
for (const id of ["filter-scenario", "filter-outcome", "filter-text"]) {
  $(id).addEventListener("input", renderEpisodes);
}
$("slider").addEventListener("input", (event) => { pause(); seek(Number(event.target.value)); });
$("play").addEventListener("click", () => (state.playing ? pause() : play()));
$("run").addEventListener("click", runQuery);
$("explain-goal").addEventListener("click", () => explain(chosenRules(), $("goal").value.trim()));
$("goal").addEventListener("keydown", (event) => {
  if (event.key === "Enter" && !event.shiftKey) { event.preventDefault(); runQuery(); }
});
for (const button of document.querySelectorAll(".tabs button")) {
  button.addEventListener("click", () => showTab(button.dataset.tab));
}
for (const button of document.querySelectorAll("[data-figure]")) {
  button.addEventListener("click", () => showFigure(button.dataset.figure));
}
document.addEventListener("keydown", (event) => {
  if (event.key === " " && event.target === document.body) {
    event.preventDefault();
    if (state.playing) pause(); else play();
  }
});
new ResizeObserver(() => renderTimeline()).observe($("timeline"));

loadEpisodes().then(loadRules).then(() => {
  window.studio.ready = true;
  setStatus("ready");
  if (state.episodes.length) select(state.episodes[0].key);
}).catch((error) => setStatus(`error: ${error.message || error}`));
