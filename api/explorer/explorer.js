// The scenario explorer: edits a scenario document in a form and sends it to the service's
// API (/v1/...). The complete scenario (`state.scenario`) is the one source of truth; the
// form fields and the JSON text are views of it. Nothing is loaded from outside the service.
"use strict";

const DEG = 180 / Math.PI;

/** The plant's states and actuators, as the service names them (GET /v1/channels, see
 * `loadChannels`): `key` is the name in documents and results; angles are shown in deg. */
let CHANNELS = [];
let ACTUATORS = [];

const RUN_FIGURES = ["tracking", "estimates", "controls"];

/** Scalar fields: element id and JSON Pointer; `number` ones are read as numbers (empty is null). */
const SIMPLE_FIELDS = [
  { id: "controller", pointer: "/controller" },
  { id: "mode", pointer: "/mode" },
  { id: "solver", pointer: "/solver" },
  { id: "rtol", pointer: "/rtol", number: true },
  { id: "duration", pointer: "/duration", number: true },
  { id: "step", pointer: "/step", number: true },
  { id: "comm_step", pointer: "/comm_step", number: true },
  { id: "m_max", pointer: "/gains/m_max", number: true },
  { id: "governor", pointer: "/gains/governor", boolean: true },
];

/** The fault kinds beyond the loss of effectiveness (`actuator_faults`, `sensor_faults`):
 * element id, pointer, label, display scale, and whether the value is a signal (a bias,
 * edited as a constant) or a time (`stuck_at`). */
let FAULT_KINDS = [];
const faultKinds = () => [
  ...ACTUATORS.flatMap((a) => [
    { id: `stuck-${a.key}`, pointer: `/actuator_faults/${a.key}/stuck_at`, label: `${a.label} stuck from (s)`, scale: 1, signal: false },
    { id: `bias-${a.key}`, pointer: `/actuator_faults/${a.key}/bias`, label: `${a.label} bias (${a.unit})`, scale: a.scale, signal: true },
  ]),
  ...CHANNELS.map((c) => ({ id: `sensor-bias-${c.key}`, pointer: `/sensor_faults/${c.key}/bias`, label: `${c.label} sensor bias (${c.unit})`, scale: c.scale, signal: true })),
];

/** Parameters a campaign can vary: label, unit, default range, and the pointers in `scenario`. */
let CAMPAIGN_PARAMETERS = [];
const campaignParameters = () => [
  ...ACTUATORS.map((a) => ({
    id: `${a.key}-magnitude`, label: `σ after the ${a.label} fault`, unit: "1", range: [0.3, 1],
    paths: (s) => (faultShape(s.faults?.[a.key]).editable ? [`/faults/${a.key}/points/2/1`] : null),
  })),
  ...ACTUATORS.map((a) => ({
    id: `${a.key}-onset`, label: `onset of the ${a.label} step fault`, unit: "s", range: [10, 40],
    paths: (s) => (faultShape(s.faults?.[a.key]).shape === "step" ? [`/faults/${a.key}/points/1/0`, `/faults/${a.key}/points/2/0`] : null),
  })),
  { id: "zeta", label: "gain ζ", unit: "1", range: [30, 70], paths: () => ["/gains/zeta"] },
  { id: "m0", label: "initial sliding gain m0", unit: "1", range: [0.05, 0.3], paths: () => ["/gains/m0"] },
  { id: "chi-amplitude", label: "χ reference amplitude", unit: "rad", range: [0.2, 0.8],
    paths: (s) => (s.reference?.chi?.sine ? ["/reference/chi/sine/amplitude"] : null) },
];

/** The channel lists from the service, then the campaign parameters built on them. */
async function loadChannels() {
  const channels = await getJson("/v1/channels");
  const shown = (c) => (c.unit === "rad" ? { unit: "deg", scale: DEG } : { unit: c.unit, scale: 1 });
  CHANNELS = channels.states.map((c) => ({ key: c.name, label: c.symbol, ...shown(c) }));
  ACTUATORS = channels.actuators.map((c) => ({ key: c.name, label: `${c.description} ${c.symbol}`, ...shown(c) }));
  CAMPAIGN_PARAMETERS = campaignParameters();
  FAULT_KINDS = faultKinds();
}

const state = { scenario: null, gamma: null, jsonDirty: false, campaign: null, events: null, figureUrls: {} };

const $ = (id) => document.getElementById(id);

// ---------------------------------------------------------------- HTTP

/** A problem+json answer of the service (or a network failure) as an exception. */
class Problem extends Error {
  constructor(problem) {
    super(problem.detail || problem.title || "request failed");
    this.problem = problem;
  }
}

/** Sends `body` as JSON; answers the response, or throws a Problem for an error status. */
async function request(method, url, body, accept = "application/json") {
  const init = { method, headers: { accept } };
  if (body !== undefined) {
    init.headers["content-type"] = "application/json";
    init.body = JSON.stringify(body);
  }
  let response;
  try {
    response = await fetch(url, init);
  } catch (error) {
    throw new Problem({ title: "The service cannot be reached", detail: error.message });
  }
  if (!response.ok) {
    const problem = await response.json().catch(() => ({ title: response.statusText }));
    throw new Problem({ status: response.status, ...problem });
  }
  return response;
}

const getJson = async (url) => (await request("GET", url)).json();
const postJson = async (url, body) => (await request("POST", url, body)).json();

// ---------------------------------------------------------------- JSON Pointers

const segments = (pointer) => pointer.split("/").slice(1).map((s) => s.replace(/~1/g, "/").replace(/~0/g, "~"));

function getPointer(document, pointer) {
  return segments(pointer).reduce((node, key) => (node == null ? undefined : node[key]), document);
}

function setPointer(document, pointer, value) {
  const keys = segments(pointer);
  const last = keys.pop();
  const parent = keys.reduce((node, key) => (node[key] ??= {}), document);
  parent[last] = value;
}

// ---------------------------------------------------------------- numbers

/** Rounds away the binary noise of unit conversions (30.000000000000004 -> 30). */
const tidy = (x) => Number(x.toPrecision(12));

function format(x) {
  if (x === null || x === undefined || !Number.isFinite(x)) return "—";
  if (x === 0) return "0";
  const magnitude = Math.abs(x);
  return magnitude >= 1e5 || magnitude < 1e-4 ? x.toExponential(2) : String(Number(x.toPrecision(3)));
}

function readNumber(input) {
  return input.value.trim() === "" ? null : input.valueAsNumber;
}

// ---------------------------------------------------------------- faults

/** What the form can show of a fault signal: shape (none, step, ramp or custom), onset, magnitude, ramp time. */
function faultShape(signal) {
  if (signal?.constant === 1) return { shape: "none", editable: false, extra: 0 };
  const points = signal?.points;
  if (!points || points.length < 3 || points[0][1] !== points[1][1]) return { shape: "custom", editable: false, extra: 0 };
  const [, [onset], [end, magnitude]] = points;
  return { shape: end === onset ? "step" : "ramp", editable: true, onset, magnitude, ramp: end - onset, extra: points.length - 3 };
}

/** The signal of the form's fields: healthy (1) until `onset`, then `magnitude`, reached at once or over `ramp` s. */
function faultSignal({ shape, onset, magnitude, ramp }) {
  if (shape === "none") return { constant: 1 };
  const end = shape === "ramp" ? onset + ramp : onset;
  return { points: [[0, 1], [onset, 1], [end, magnitude]] };
}

function faultFieldset(actuator) {
  const key = actuator.key;
  const fieldset = document.createElement("fieldset");
  fieldset.className = "fault";
  fieldset.dataset.pointer = `/faults/${key}`;
  fieldset.innerHTML = `
    <legend>${actuator.label}</legend>
    <div class="field"><label for="fault-${key}-shape">Shape</label>
      <select id="fault-${key}-shape"><option value="none">none (healthy)</option><option value="step">step</option><option value="ramp">ramp</option>
        <option value="custom" disabled>custom (see the JSON)</option></select></div>
    <div class="field"><label for="fault-${key}-onset">Onset (s)</label>
      <input id="fault-${key}-onset" type="number" step="any" min="0"></div>
    <div class="field"><label for="fault-${key}-magnitude">σ after the fault</label>
      <input id="fault-${key}-magnitude" type="number" step="any" min="0" max="1"></div>
    <div class="field"><label for="fault-${key}-ramp">Ramp time (s)</label>
      <input id="fault-${key}-ramp" type="number" step="any" min="0"></div>
    <p class="hint" id="fault-${key}-hint"></p>`;
  // Both events: WebDriver and some browsers fire only `change` when an option is picked.
  for (const type of ["input", "change"]) fieldset.addEventListener(type, () => writeFault(key));
  return fieldset;
}

function faultInputs(key) {
  return Object.fromEntries(["shape", "onset", "magnitude", "ramp"].map((name) => [name, $(`fault-${key}-${name}`)]));
}

/** Defaults of the fields when the scenario's signal has no onset or magnitude to show. */
const FAULT_DEFAULTS = { onset: 20, magnitude: 0.6, ramp: 0 };

function showFault(key) {
  const parsed = faultShape(state.scenario.faults[key]);
  const inputs = faultInputs(key);
  const values = parsed.editable ? parsed : FAULT_DEFAULTS;
  inputs.shape.value = parsed.shape;
  for (const name of ["onset", "magnitude", "ramp"]) inputs[name].value = tidy(values[name]);
  showFaultState(key, parsed);
}

function showFaultState(key, parsed) {
  const inputs = faultInputs(key);
  inputs.ramp.disabled = inputs.shape.value !== "ramp";
  $(`fault-${key}-hint`).textContent = faultHint(parsed);
}

function faultHint(parsed) {
  if (parsed.shape === "custom") return "The scenario's signal is custom (see the JSON); editing these fields replaces it.";
  if (parsed.extra > 0) return `The scenario's signal has ${parsed.extra} more point(s), e.g. a recovery (see the JSON); editing replaces it.`;
  return "";
}

function writeFault(key) {
  const inputs = faultInputs(key);
  const fields = { shape: inputs.shape.value, onset: readNumber(inputs.onset) ?? 0, magnitude: readNumber(inputs.magnitude) ?? 1, ramp: readNumber(inputs.ramp) ?? 0 };
  state.scenario.faults[key] = faultSignal(fields);
  scenarioChanged();
  showFaultState(key, faultShape(state.scenario.faults[key]));
}

/** The fields of the other fault kinds, each with its hint (for a bias the form cannot show). */
function faultKindFields() {
  return FAULT_KINDS.map((kind) => {
    const div = document.createElement("div");
    div.className = "field";
    div.innerHTML = `<label for="${kind.id}">${kind.label}</label>
      <input id="${kind.id}" type="number" step="any" data-pointer="${kind.pointer}" aria-describedby="${kind.id}-hint">
      <p class="hint" id="${kind.id}-hint"></p>`;
    for (const type of ["input", "change"]) div.querySelector("input").addEventListener(type, () => writeFaultKind(kind));
    return div;
  });
}

function showFaultKinds() {
  for (const kind of FAULT_KINDS) {
    const value = getPointer(state.scenario, kind.pointer) ?? null;
    const number = kind.signal ? value?.constant : value;
    const custom = kind.signal && value !== null && typeof number !== "number";
    $(kind.id).value = typeof number === "number" ? tidy(number * kind.scale) : "";
    $(`${kind.id}-hint`).textContent = custom ? "The scenario's bias is a signal the form cannot show (see the JSON); editing replaces it." : "";
  }
}

function writeFaultKind(kind) {
  const value = readNumber($(kind.id));
  const scaled = value === null ? null : value / kind.scale;
  setPointer(state.scenario, kind.pointer, kind.signal && scaled !== null ? { constant: scaled } : scaled);
  scenarioChanged();
  $(`${kind.id}-hint`).textContent = "";
}

// ---------------------------------------------------------------- references

/** The gamma reference peak (deg) and how to write a new one, or null when the signal has no such knob. */
function gammaReference(signal) {
  if (typeof signal?.constant === "number") return { peak: signal.constant, scaled: (peak) => ({ constant: peak }) };
  if (!Array.isArray(signal?.points)) return null;
  const peak = signal.points.reduce((best, [, v]) => (Math.abs(v) > Math.abs(best) ? v : best), 0);
  if (peak === 0) return null;
  return { peak, scaled: (next) => ({ points: signal.points.map(([t, v]) => [t, (v * next) / peak]) }) };
}

function showReferences() {
  const chi = state.scenario.reference?.chi?.sine;
  $("chi-amplitude").disabled = !chi;
  $("chi-amplitude").value = chi ? tidy(chi.amplitude * DEG) : "";
  // The shape is kept while the peak is edited, so that a peak of 0 can grow again.
  state.gamma = gammaReference(state.scenario.reference?.gamma);
  $("gamma-amplitude").disabled = !state.gamma;
  $("gamma-amplitude").value = state.gamma ? tidy(state.gamma.peak * DEG) : "";
}

function writeChiAmplitude() {
  state.scenario.reference.chi.sine.amplitude = readNumber($("chi-amplitude")) / DEG;
  scenarioChanged();
}

function writeGammaPeak() {
  state.scenario.reference.gamma = state.gamma.scaled(readNumber($("gamma-amplitude")) / DEG);
  scenarioChanged();
}

// ---------------------------------------------------------------- the form

function showForm() {
  for (const field of SIMPLE_FIELDS) {
    const value = getPointer(state.scenario, field.pointer);
    if (field.boolean) $(field.id).checked = Boolean(value);
    else $(field.id).value = value === null || value === undefined ? "" : value;
  }
  ACTUATORS.forEach((a) => showFault(a.key));
  showFaultKinds();
  showReferences();
  $("m0").textContent = state.scenario.gains?.m0 ?? "?";
  showJson();
  showVariations();
}

function showJson() {
  $("scenario-json").value = JSON.stringify(state.scenario, null, 2);
  state.jsonDirty = false;
}

function writeSimpleField(field) {
  const input = $(field.id);
  const value = field.boolean ? input.checked : field.number ? readNumber(input) : input.value;
  setPointer(state.scenario, field.pointer, value);
  scenarioChanged();
}

function scenarioChanged() {
  showJson();
  showVariations();
}

/** The scenario to send: the JSON text when it was edited (applied first), else the form's. */
async function currentScenario() {
  if (state.jsonDirty && !(await applyJson())) return null;
  return state.scenario;
}

/** Sections that merge key by key over the preset, as the service merges them. */
const SECTIONS = ["plant", "initial", "gains", "reference", "faults", "disturbance", "noise", "actuator_faults", "sensor_faults"];

/** The document merged over its preset, so that the form shows every field (the service checks the rest). */
async function completeScenario(document) {
  const scenario = await getJson(`/v1/presets/${encodeURIComponent(document.preset ?? "paper")}`);
  for (const [key, value] of Object.entries(document)) {
    const merges = SECTIONS.includes(key) && typeof value === "object" && value !== null && !Array.isArray(value);
    scenario[key] = merges ? { ...scenario[key], ...value } : value;
  }
  return scenario;
}

async function applyJson() {
  clearErrors();
  const text = $("scenario-json");
  try {
    const document = JSON.parse(text.value);
    if (typeof document !== "object" || document === null || Array.isArray(document)) throw new Error("a scenario is a JSON object");
    state.scenario = await completeScenario(document);
  } catch (error) {
    $("advanced").open = true;
    showFieldError(text, `Not applied: ${error.message}`);
    return false;
  }
  showForm();
  return true;
}

async function loadPreset(name) {
  clearErrors();
  setStatus(`Loading the preset ${name}…`);
  try {
    state.scenario = await getJson(`/v1/presets/${encodeURIComponent(name)}`);
    showForm();
    setStatus(`Preset ${name} loaded.`);
  } catch (error) {
    showProblem(error, "scenario");
  }
}

async function loadPresets() {
  const presets = await getJson("/v1/presets");
  const select = $("preset");
  for (const preset of presets) select.add(new Option(preset.name, preset.name));
  const describe = () => { $("preset-hint").textContent = presets.find((p) => p.name === select.value)?.description ?? ""; };
  select.addEventListener("change", () => { describe(); loadPreset(select.value); });
  describe();
  await loadPreset(select.value);
}

// ---------------------------------------------------------------- errors and status

function setStatus(text) {
  $("status").textContent = text;
}

function clearErrors() {
  document.querySelectorAll(".field-error").forEach((p) => p.remove());
  document.querySelectorAll("[aria-invalid]").forEach((element) => {
    element.removeAttribute("aria-invalid");
    if (element.dataset.describedby) element.setAttribute("aria-describedby", element.dataset.describedby);
    else element.removeAttribute("aria-describedby");
  });
}

/** Shows `message` under the control (or group) `target`, linked to it for assistive technology. */
function showFieldError(target, message) {
  const container = target.closest(".field, fieldset, .variation");
  const error = document.createElement("p");
  error.className = "field-error";
  error.id = `error-${target.id || container.dataset.pointer.replace(/\W+/g, "-")}`;
  error.textContent = message;
  container.append(error);
  target.dataset.describedby ??= target.getAttribute("aria-describedby") ?? "";
  target.setAttribute("aria-invalid", "true");
  target.setAttribute("aria-describedby", `${target.dataset.describedby} ${error.id}`.trim());
  (target.matches("input, select, textarea") ? target : target.querySelector("input, select, textarea"))?.focus();
}

/** The control that shows errors at `pointer`: the exact field, else the closest enclosing group. */
function controlFor(root, pointer) {
  let best = null;
  for (const element of root.querySelectorAll("[data-pointer]")) {
    const own = element.dataset.pointer;
    const encloses = own !== "" && (pointer === own || pointer.startsWith(`${own}/`));
    if (encloses && (!best || own.length > best.dataset.pointer.length)) best = element;
  }
  return best;
}

/** Shows a problem next to the field it names: in the scenario form, or in the campaign form (pointers under /scenario go to the scenario form). */
function showProblem(error, context) {
  const problem = error.problem ?? { detail: error.message };
  let field = problem.field ?? "";
  let root = $("scenario-form");
  if (context === "campaign") {
    if (field.startsWith("/scenario")) field = field.slice("/scenario".length);
    else root = $("campaign-form");
  }
  // What no field of the form shows goes next to the JSON (or the campaign's case count).
  const fallback = root === $("campaign-form") ? $("samples") : $("scenario-json");
  const target = controlFor(root, field) ?? fallback;
  const text = `${problem.title ?? "Error"}${field ? ` at ${field}` : ""}: ${problem.detail ?? ""}`;
  if (target.id === "scenario-json") $("advanced").open = true;
  showFieldError(target, text);
  setStatus(text);
}

/** Runs `task` on the current scenario with the action buttons disabled; shows its error next to its field. */
async function withScenario(message, context, task) {
  const scenario = await currentScenario();
  if (!scenario) return;
  const buttons = document.querySelectorAll("#scenario-form button, #campaign-start");
  buttons.forEach((b) => { b.disabled = true; });
  clearErrors();
  setStatus(message);
  const started = performance.now();
  try {
    const done = await task(scenario);
    setStatus(`${done} (${((performance.now() - started) / 1000).toFixed(1)} s).`);
  } catch (error) {
    showProblem(error, context);
  } finally {
    buttons.forEach((b) => { b.disabled = false; });
  }
}

// ---------------------------------------------------------------- run and compare

/** The scenario with samples only at its start and end: the metrics use every step anyway. */
function metricsOnly(scenario) {
  const base = scenario.mode === "sampled" ? scenario.comm_step : scenario.step;
  if (!(base > 0) || !(scenario.duration > 0)) return scenario;
  return { ...scenario, output_interval: base * Math.max(1, Math.floor(scenario.duration / base)) };
}

/** Shows the SVG of `response` in `img`, through a blob: URL that replaces the image's previous one. */
async function showSvg(img, response) {
  const url = URL.createObjectURL(await response.blob());
  URL.revokeObjectURL(state.figureUrls[img.id]);
  state.figureUrls[img.id] = url;
  img.src = url;
}

async function showFigure(img, url, scenario) {
  await showSvg(img, await request("POST", url, scenario, "image/svg+xml"));
}

/** Replaces the rows of `table`: the first cell of each is its header; a cell is text or `{text, metric, value, element}`. */
function fillTable(table, rows) {
  const body = table.tBodies[0];
  body.replaceChildren();
  for (const cells of rows) {
    const row = body.insertRow();
    cells.forEach((cell, i) => row.append(tableCell(cell, i === 0)));
  }
}

function tableCell(cell, header) {
  const element = document.createElement(header ? "th" : "td");
  if (header) element.scope = "row";
  element.textContent = cell.text ?? cell;
  if (cell.element) element.append(cell.element);
  if (cell.metric) {
    element.dataset.metric = cell.metric;
    element.dataset.value = cell.value;
  }
  return element;
}

const metricCell = (metric, value) => ({ metric, value, text: format(value) });

function convergenceText(entries) {
  if (entries.length === 0) return "no change";
  return entries.map((c) => (c.time_to_converge === null ? `after ${format(c.fault_at)} s: not converged` : `${format(c.time_to_converge)} s after ${format(c.fault_at)} s`)).join("; ");
}

/** What the flag of `actuator` said (metrics `fdi`): each fault onset's detection time, or not flagged. */
function flagText(detections) {
  if (detections.length === 0) return "no fault";
  return detections.map((d) => {
    if (d.detection_time === null) return `after ${format(d.fault_at)} s: not flagged`;
    return `${format(d.detection_time)} s after ${format(d.fault_at)} s${d.isolated ? "" : " (not isolated)"}`;
  }).join("; ");
}

/** With the reference governor, what the governed reference cost against the mission's (metrics `mission_error`). */
function showMissionPrice(m) {
  const price = $("mission-price");
  price.hidden = !m.mission_error;
  if (!m.mission_error) return;
  const chi = CHANNELS.find((c) => c.key === "chi");
  price.dataset.rms = m.mission_error.chi * chi.scale;
  price.dataset.final = m.mission_error.final.chi * chi.scale;
  price.textContent = `Governed reference: the heading flown misses the mission's by RMS ${format(m.mission_error.chi * chi.scale)} deg, ${format(m.mission_error.final.chi * chi.scale)} deg at the end.`;
}

function showMetrics(result) {
  const m = result.metrics;
  fillTable($("tracking-metrics"), CHANNELS.map((c) => [
    `${c.label} (${c.unit})`,
    ...["rms_error", "max_abs_error", "iae"].map((name) => metricCell(`${name}.${c.key}`, m[name][c.key] * c.scale)),
  ]));
  fillTable($("estimate-metrics"), ACTUATORS.map((a) => [
    a.label,
    metricCell(`sigma_hat_final.${a.key}`, m.sigma_hat_final[a.key]),
    { text: convergenceText(m.sigma_convergence[a.key]), metric: `sigma_convergence.${a.key}`, value: m.sigma_convergence[a.key][0]?.time_to_converge ?? "" },
    (() => {
      const detections = m.fdi.detections.filter((d) => d.actuator === a.key);
      return { text: flagText(detections), metric: `fdi.${a.key}`, value: detections[0]?.detection_time ?? "" };
    })(),
  ]));
  showMissionPrice(m);
  const outcome = $("run-outcome");
  const diverged = result.status === "diverged";
  outcome.classList.toggle("diverged", diverged);
  outcome.textContent = diverged
    ? `Diverged at t = ${format(result.diverged_at)} s: ${result.message} (metrics up to then)`
    : `Completed: ${state.scenario.controller === "baseline" ? "baseline" : "FTC"} controller, ${format(state.scenario.duration)} s simulated.`;
}

/** Scrolls `section` into view when it starts below the window (the narrow layout puts results under the form). */
function reveal(section) {
  if (section.getBoundingClientRect().top > window.innerHeight) section.scrollIntoView();
}

async function run() {
  await withScenario("Running the scenario…", "scenario", async (scenario) => {
    const result = await postJson("/v1/simulations", metricsOnly(scenario));
    $("run-section").hidden = false;
    showMetrics(result);
    await Promise.all(RUN_FIGURES.map((figure) => showFigure($(`figure-${figure}`), `/v1/plots?figure=${figure}`, scenario)));
    reveal($("run-section"));
    return `Run ${result.status}${result.status === "diverged" ? ` at t = ${format(result.diverged_at)} s` : ""}`;
  });
}

async function compare() {
  await withScenario("Comparing FTC and the baseline…", "scenario", async (scenario) => {
    const comparison = await postJson("/v1/comparisons", metricsOnly(scenario));
    $("compare-section").hidden = false;
    fillTable($("ratios"), CHANNELS.map((c) => [
      `${c.label} (${c.unit})`,
      metricCell(`ftc.rms_error.${c.key}`, comparison.ftc.metrics.rms_error[c.key] * c.scale),
      metricCell(`baseline.rms_error.${c.key}`, comparison.baseline.metrics.rms_error[c.key] * c.scale),
      metricCell(`ratios.rms_error.${c.key}`, comparison.ratios.rms_error[c.key]),
      metricCell(`ratios.max_abs_error.${c.key}`, comparison.ratios.max_abs_error[c.key]),
    ]));
    await showFigure($("figure-comparison"), "/v1/plots?figure=comparison", scenario);
    reveal($("compare-section"));
    return "Comparison done";
  });
}

// ---------------------------------------------------------------- downloads

function saveBlob(blob, name) {
  const link = document.createElement("a");
  link.href = URL.createObjectURL(blob);
  link.download = name;
  document.body.append(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(link.href), 10_000);
}

async function downloadResult(accept, name) {
  await withScenario(`Computing ${name}…`, "scenario", async (scenario) => {
    saveBlob(await (await request("POST", "/v1/simulations", scenario, accept)).blob(), name);
    return `${name} downloaded`;
  });
}

async function downloadScenario() {
  const scenario = await currentScenario();
  if (scenario) saveBlob(new Blob([JSON.stringify(scenario, null, 2)], { type: "application/json" }), "scenario.json");
}

// ---------------------------------------------------------------- campaigns

function variationFields(i) {
  const div = document.createElement("div");
  div.className = "variation";
  div.dataset.pointer = `/variations/${i}`;
  const optional = i > 0 ? '<option value="">none</option>' : "";
  div.innerHTML = `
    <div class="field"><label for="vary-${i}">Parameter ${i + 1}</label>
      <select id="vary-${i}">${optional}${CAMPAIGN_PARAMETERS.map((p) => `<option value="${p.id}">${p.label}${p.unit === "1" ? "" : ` (${p.unit})`}</option>`).join("")}</select></div>
    <div class="field"><label for="vary-${i}-low">Low</label><input id="vary-${i}-low" type="number" step="any"></div>
    <div class="field"><label for="vary-${i}-high">High</label><input id="vary-${i}-high" type="number" step="any"></div>`;
  div.querySelector("select").addEventListener("change", () => showRange(i));
  return div;
}

function showRange(i) {
  const parameter = CAMPAIGN_PARAMETERS.find((p) => p.id === $(`vary-${i}`).value);
  $(`vary-${i}-low`).disabled = $(`vary-${i}-high`).disabled = !parameter;
  if (parameter) [$(`vary-${i}-low`).value, $(`vary-${i}-high`).value] = parameter.range;
}

/** Enables the parameters that point into the current scenario. */
function showVariations() {
  for (const select of document.querySelectorAll("#variations select")) {
    for (const option of select.options) {
      const parameter = CAMPAIGN_PARAMETERS.find((p) => p.id === option.value);
      option.disabled = Boolean(parameter) && !parameter.paths(state.scenario);
    }
  }
}

function campaignSpec(scenario) {
  const variations = [0, 1].flatMap((i) => {
    const parameter = CAMPAIGN_PARAMETERS.find((p) => p.id === $(`vary-${i}`).value);
    if (!parameter) return [];
    const paths = parameter.paths(scenario) ?? [];
    return [{ path: paths.length === 1 ? paths[0] : paths, uniform: [readNumber($(`vary-${i}-low`)), readNumber($(`vary-${i}-high`))] }];
  });
  const chi = readNumber($("success-chi"));
  return {
    scenario,
    variations,
    samples: readNumber($("samples")),
    seed: readNumber($("seed")),
    success: chi === null ? {} : { max_rms_error: { chi: chi / DEG } },
  };
}

function showProgress(summary) {
  const { done, total } = summary.progress;
  const bar = $("campaign-progress");
  bar.max = Math.max(total, 1);
  bar.value = done;
  const percent = total ? Math.floor((100 * done) / total) : 0;
  $("campaign-status").textContent = `${summary.status}: ${done} / ${total} cases (${percent} %)`;
}

async function startCampaign() {
  await withScenario("Starting the campaign…", "campaign", async (scenario) => {
    const spec = campaignSpec(scenario);
    const summary = await postJson("/v1/campaigns", spec);
    state.campaign = summary.id;
    state.events?.close();
    $("campaign-results").hidden = true;
    $("campaign-cancel").disabled = false;
    showProgress(summary);
    follow(summary.id);
    return `Campaign ${summary.id} started with ${summary.progress.total} cases`;
  });
}

/** Follows a job's server-sent events (`url`): `onProgress` for each summary, `onEnd` for the final one. */
function followEvents(url, onProgress, onEnd) {
  const events = new EventSource(url);
  events.addEventListener("progress", (event) => onProgress(JSON.parse(event.data)));
  events.addEventListener("end", (event) => {
    events.close();
    onEnd(JSON.parse(event.data));
  });
  return events;
}

/** Follows the campaign's server-sent events until its `end` event. */
function follow(id) {
  state.events = followEvents(`/v1/campaigns/${id}/events`, showProgress, (summary) => {
    showProgress(summary);
    $("campaign-cancel").disabled = true;
    showCampaign(id, summary).catch((error) => setStatus(error.message));
  });
}

async function cancelCampaign() {
  $("campaign-cancel").disabled = true;
  try {
    await request("DELETE", `/v1/campaigns/${state.campaign}`);
    setStatus("Cancelling the campaign: the cases running finish, no new one starts.");
  } catch (error) {
    setStatus(error.message);
  }
}

async function showCampaign(id, summary) {
  const detail = await getJson(`/v1/campaigns/${id}?limit=1000`);
  setStatus(`Campaign ${summary.status}: ${detail.aggregates.finished} cases finished, ${detail.aggregates.successes} successes.`);
  if (detail.aggregates.finished === 0) return;
  $("campaign-results").hidden = false;
  const byIndex = new Map(detail.cases.map((c) => [c.index, c]));
  fillTable($("worst-cases"), detail.aggregates.worst_cases.map((index) => caseRow(detail.spec, byIndex.get(index))));
  const parameter = [detail.spec.variations[0].path].flat()[0];
  $("campaign-caption").textContent = `RMS e_χ against ${parameterLabel(detail.spec.scenario, parameter)}; ${format(detail.aggregates.success_rate * 100)} % successes`;
  await showSvg($("figure-campaign"), await request("GET", `/v1/campaigns/${id}/plot?parameter=${encodeURIComponent(parameter)}`, undefined, "image/svg+xml"));
}

function caseRow(spec, outcome) {
  const open = document.createElement("button");
  open.type = "button";
  open.textContent = "Open as a run";
  open.setAttribute("aria-label", `Open case ${outcome.index} as a single run`);
  open.addEventListener("click", () => openCase(spec, outcome));
  const parameters = Object.entries(outcome.parameters).map(([path, value]) => `${parameterLabel(spec.scenario, path)} = ${format(value)}`).join(", ");
  const status = outcome.success ? outcome.status : `${outcome.status}, failed`;
  const row = [String(outcome.index), status, parameters, metricCell("rms_error.chi", outcome.metrics ? outcome.metrics.rms_error.chi * DEG : null)];
  return [...row, { element: open, text: "" }];
}

/** The label of the campaign parameter whose first pointer is `path` (else the pointer itself). */
function parameterLabel(scenario, path) {
  return CAMPAIGN_PARAMETERS.find((p) => p.paths(scenario)?.[0] === path)?.label ?? path;
}

/** The scenario of one case: the campaign's scenario with each variation's value set at its paths. */
function caseScenario(spec, outcome) {
  const scenario = structuredClone(spec.scenario);
  for (const variation of spec.variations) {
    const paths = [variation.path].flat();
    paths.forEach((path) => setPointer(scenario, path, outcome.parameters[paths[0]]));
  }
  return scenario;
}

async function openCase(spec, outcome) {
  state.scenario = caseScenario(spec, outcome);
  showForm();
  await run();
  $("run-section").scrollIntoView();
}

// ---------------------------------------------------------------- benchmark

/** The scorecard's columns: header, and the cell of a case score (`report.designs[d].cases[c]`). */
const BENCHMARK_COLUMNS = [
  ["success", (c) => `${format(100 * c.success_rate)} % of ${c.flights}`],
  ["RMS e_V (m/s)", (c) => metricCell("rms_error.V", c.rms_error?.V ?? null)],
  ["RMS e_γ (deg)", (c) => metricCell("rms_error.gamma", c.rms_error ? c.rms_error.gamma * DEG : null)],
  ["RMS e_χ (deg)", (c) => metricCell("rms_error.chi", c.rms_error ? c.rms_error.chi * DEG : null)],
  ["σ^ converged, worst (s)", (c) => (c.loe_convergence ? eventsText(c.loe_convergence) : "–")],
  ["faults flagged, worst (s)", (c) => (c.fdi ? eventsText(c.fdi.detection) : c.completed ? "not reported" : "–")],
  ["recovered, worst (s)", (c) => `${c.recovery.settled}/${c.recovery.events}, ${c.recovery.worst === null ? "–" : format(c.recovery.worst)}`],
  ["at a limit", (c) => (c.saturation ? `${format(100 * Math.max(...ACTUATORS.map((a) => c.saturation[a.key])))} %` : "–")],
];

/** Settled events of the three actuators out of all, and the worst time. */
function eventsText(perActuator) {
  const events = ACTUATORS.map((a) => perActuator[a.key]);
  const worst = Math.max(...events.map((e) => e.worst ?? -Infinity));
  const count = (key) => events.reduce((sum, e) => sum + e[key], 0);
  return `${count("settled")}/${count("events")}, ${worst === -Infinity ? "–" : format(worst)}`;
}

function benchmarkProgress(run) {
  const { done, total } = run.progress;
  const bar = $("benchmark-progress");
  bar.max = Math.max(total, 1);
  bar.value = done;
  $("benchmark-status").textContent = `${run.status}: ${done} / ${total} flights (${total ? Math.floor((100 * done) / total) : 0} %)`;
}

/** One table per design: a row per case, in suite order. */
function showBenchmark(report) {
  const tables = Object.entries(report.designs).map(([name, design]) => {
    const table = document.createElement("table");
    table.id = `benchmark-${name}`;
    table.createCaption().textContent = `${name}: ${format(100 * design.success_rate)} % of ${design.flights} flights successful, ${design.cases_passed} of ${Object.keys(design.cases).length} cases passed`;
    const head = table.createTHead().insertRow();
    for (const header of ["case", ...BENCHMARK_COLUMNS.map(([h]) => h)]) {
      const th = document.createElement("th");
      th.scope = "col";
      th.textContent = header;
      head.append(th);
    }
    table.createTBody();
    fillTable(table, report.case_names.filter((c) => design.cases[c]).map((c) => [c, ...BENCHMARK_COLUMNS.map(([, cell]) => cell(design.cases[c]))]));
    return table;
  });
  const heading = document.createElement("p");
  heading.textContent = `suite ${report.suite}${report.reduced ? " (reduced)" : ""}, commit ${report.commit}, ${report.cores} cores`;
  $("benchmark-results").replaceChildren(heading, ...tables);
  $("benchmark-results").hidden = false;
}

async function startBenchmark() {
  clearErrors();
  const designs = [...document.querySelectorAll('#benchmark-designs input[name="design"]:checked')].map((i) => i.value);
  const button = $("benchmark-start");
  button.disabled = true;
  try {
    const run = await postJson("/v1/benchmarks", { designs, reduced: $("benchmark-reduced").checked });
    setStatus(`Benchmark ${run.id} started with ${run.progress.total} flights`);
    $("benchmark-results").hidden = true;
    benchmarkProgress(run);
    listBenchmarks().catch((error) => setStatus(error.message));
    followEvents(`/v1/benchmarks/${run.id}/events`, benchmarkProgress, (summary) => {
      benchmarkProgress(summary);
      button.disabled = false;
      const ended = `Benchmark ${summary.status}${summary.message ? `: ${summary.message}` : ""}`;
      Promise.all([summary.status === "completed" ? openBenchmark(summary.id) : null, listBenchmarks()])
        .then(() => setStatus(ended))
        .catch((error) => setStatus(error.message));
    });
  } catch (error) {
    if (error.problem?.field) showFieldError(controlFor($("benchmark-form"), error.problem.field) ?? $("benchmark-designs"), error.message);
    setStatus(error.message);
    button.disabled = false;
  }
}

/** Shows the report of the completed run `id`. */
async function openBenchmark(id) {
  const run = await getJson(`/v1/benchmarks/${id}`);
  showBenchmark(run.report);
}

/** The past runs, newest first (the last page of the list), each completed one with a button showing its report. */
async function listBenchmarks() {
  const first = await getJson("/v1/benchmarks?limit=1");
  const limit = 20;
  const list = await getJson(`/v1/benchmarks?offset=${Math.max(first.total - limit, 0)}&limit=${limit}`);
  const rows = list.benchmarks.reverse().map((run) => {
    const row = [run.id.slice(0, 8), run.status, `${run.progress.done} / ${run.progress.total}`];
    if (run.status !== "completed") return [...row, ""];
    const open = document.createElement("button");
    open.type = "button";
    open.textContent = "Show";
    open.setAttribute("aria-label", `Show the scorecard of run ${run.id}`);
    open.addEventListener("click", () => openBenchmark(run.id).catch((error) => setStatus(error.message)));
    return [...row, { element: open, text: "" }];
  });
  fillTable($("benchmark-runs"), rows);
  $("benchmark-runs").hidden = rows.length === 0;
}

// ---------------------------------------------------------------- start

function bindForm() {
  $("faults").append(...ACTUATORS.map(faultFieldset));
  $("fault-kinds").append(...faultKindFields());
  $("variations").append(variationFields(0), variationFields(1));
  showRange(0);
  showRange(1);
  for (const field of SIMPLE_FIELDS) {
    for (const type of ["input", "change"]) $(field.id).addEventListener(type, () => writeSimpleField(field));
  }
  $("chi-amplitude").addEventListener("input", writeChiAmplitude);
  $("gamma-amplitude").addEventListener("input", writeGammaPeak);
  $("scenario-json").addEventListener("input", () => { state.jsonDirty = true; });
  $("apply-json").addEventListener("click", applyJson);
  $("scenario-form").addEventListener("submit", (event) => { event.preventDefault(); run(); });
  $("compare").addEventListener("click", compare);
  $("download-csv").addEventListener("click", () => downloadResult("text/csv", "result.csv"));
  $("download-json").addEventListener("click", () => downloadResult("application/json", "result.json"));
  $("download-scenario").addEventListener("click", downloadScenario);
  $("campaign-form").addEventListener("submit", (event) => { event.preventDefault(); startCampaign(); });
  $("campaign-cancel").addEventListener("click", cancelCampaign);
  $("benchmark-form").addEventListener("submit", (event) => { event.preventDefault(); startBenchmark(); });
}

document.addEventListener("DOMContentLoaded", () => {
  loadChannels()
    .then(() => {
      bindForm();
      listBenchmarks().catch((error) => setStatus(`The benchmark runs could not be listed: ${error.message}`));
      return loadPresets().catch((error) => setStatus(`The presets could not be loaded: ${error.message}`));
    })
    .catch((error) => setStatus(`The plant's channels could not be loaded: ${error.message}`));
});
