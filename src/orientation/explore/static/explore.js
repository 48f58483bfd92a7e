// The page: fields, sliders and views wired to the server's JSON API. It formats and draws;
// every number comes from the library through /api/convert and /api/interpolate.
import { MainView, InterpView } from './scene.js';

const $ = (id) => document.getElementById(id);
const SAMPLES = 97;

function make(tag, props = {}, ...children) {
  const el = document.createElement(tag);
  Object.assign(el, props);
  for (const c of children) el.append(c);
  return el;
}

function option(value, text) { return make('option', { value, textContent: text }); }

// -- requests --------------------------------------------------------------------------

let busy = 0;
function setBusy(delta) {
  busy += delta;
  document.body.dataset.pending = String(busy);
}

async function call(path, body) {
  try {
    const init = body === undefined ? {} : {
      method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body),
    };
    const response = await fetch(path, init);
    const data = await response.json();
    return { ok: response.ok, status: response.status, data };
  } catch (error) {
    return { ok: false, status: 0, data: { error: `no answer from the server: ${error}` } };
  }
}

// -- formatting ------------------------------------------------------------------------

const state = {
  info: null, input: null, source: null, last: null, lastReps: null, lastInterp: null,
  asked: 0, shown: 0, interpAsked: 0, interpShown: 0, sliderMoves: 0,
};

function fmt(x) {
  const digits = $('digits').value;
  if (digits === 'full') return String(x);
  const s = x.toFixed(Number(digits));
  return /^-0\.?0*$/.test(s) ? s.slice(1) : s;
}

const degrees = () => $('unit').value === 'deg';
const unitName = (u) => ({ deg: '°', rad: 'rad' }[u] || '');

// -- the fields ------------------------------------------------------------------------

class Field {
  constructor(id, title, labels, options = {}) {
    this.id = id;
    this.select = options.select || null;
    this.repOf = options.rep;
    this.columns = options.columns || labels.length;
    this.labelsOf = options.labels || (() => labels);
    this.inputs = [];
    this.box = make('fieldset', { className: 'rep', id: `f-${id}` });
    this.box.dataset.field = id;
    const legend = make('legend', { textContent: title });
    this.unit = make('span', { className: 'unit' });
    legend.append(this.unit);
    if (this.select) legend.append(this.select);
    this.grid = make('div', { className: 'inputs' + (this.columns === 3 ? ' three' : '') });
    this.about = make('div', { className: 'about' });
    this.status = make('div', { className: 'status' });
    this.roundtrip = make('span', { className: 'roundtrip' });
    this.lock = make('span', { className: 'lock' });
    this.note = make('span', { className: 'note' });
    this.status.append(this.roundtrip, this.lock, this.note);
    this.error = make('div', { className: 'error', role: 'alert' });
    this.box.append(legend, this.about, this.grid, this.status, this.error);
    this.build();
  }
  rep() { return this.repOf(this.select); }
  build() {
    const labels = this.labelsOf(this.select);
    this.grid.replaceChildren();
    this.inputs = labels.map((text, k) => {
      const input = make('input', { inputMode: 'decimal', spellcheck: false, autocomplete: 'off' });
      input.dataset.index = String(k);
      input.setAttribute('aria-label', `${this.id} ${text}`);
      input.addEventListener('input', () => fromField(this));
      this.grid.append(make('label', { textContent: text }, input));
      return input;
    });
  }
  values() { return this.inputs.map((i) => i.value); }
  show(values) { values.forEach((v, k) => { this.inputs[k].value = fmt(v); }); }
  mark(message, index) {
    this.box.classList.add('invalid');
    this.error.textContent = message;
    this.inputs.forEach((input, k) => input.classList.toggle('bad', index === k));
  }
  clear() {
    this.box.classList.remove('invalid');
    this.error.textContent = '';
    this.inputs.forEach((input) => input.classList.remove('bad'));
  }
}

function selectOf(items, chosen) {
  const sel = make('select');
  for (const [value, text] of items) sel.append(option(value, text));
  sel.value = chosen;
  return sel;
}

function buildFields(info) {
  const fixed = Object.fromEntries(info.fixed.map((r) => [r.name, r]));
  const seqs = Object.fromEntries(info.sequences.map((s) => [s.name, s]));
  const eulerTools = info.conventions.filter((c) => c.euler);
  const quatTools = info.conventions.filter((c) => c.quat);
  const byName = Object.fromEntries(info.conventions.map((c) => [c.name, c]));
  const seqSelect = selectOf(info.sequences.map((s) => [s.name.slice(6), `${s.name.slice(6)}: ${s.text}`]), 'ZYX');
  const toolSelect = selectOf(eulerTools.map((c) => [c.name, c.name]), 'unity');
  const quatSelect = selectOf(quatTools.map((c) => [c.name, c.name]), 'gltf');
  const fields = [
    new Field('quat', 'Quaternion (w, x, y, z), scalar first', fixed.quat.labels, { rep: () => 'quat' }),
    new Field('quat_xyzw', 'Quaternion (x, y, z, w), scalar last as in scipy, ROS, glTF', fixed['quat:xyzw'].labels,
      { rep: () => 'quat:xyzw' }),
    new Field('matrix', 'Rotation matrix, row by row (active, v\u2032 = R v)', fixed.matrix.labels,
      { rep: () => 'matrix', columns: 3 }),
    new Field('axis_angle', 'Axis and angle', fixed['axis-angle'].labels, { rep: () => 'axis-angle' }),
    new Field('rotvec', 'Rotation vector (axis \u00d7 angle)', fixed.rotvec.labels, { rep: () => 'rotvec' }),
    new Field('mrp', 'Modified Rodrigues parameters (axis \u00d7 tan(angle/4))', fixed.mrp.labels, { rep: () => 'mrp' }),
    new Field('euler', 'Euler angles', [], {
      select: seqSelect, rep: (s) => `euler:${s.value}`, labels: (s) => seqs[`euler:${s.value}`].labels,
    }),
    new Field('tool', "A tool's Euler angles", [], {
      select: toolSelect, rep: (s) => s.value, labels: (s) => byName[s.value].euler.labels,
    }),
    new Field('tool_quat', "A tool's quaternion", [], {
      select: quatSelect, rep: (s) => `${s.value}:quat`, labels: (s) => byName[s.value].quat.labels,
    }),
  ];
  const describe = (field) => {
    if (field.id === 'tool') {
      const c = byName[field.select.value];
      const axes = c.axes ? ` (x ${c.axes[0]}, y ${c.axes[1]}, z ${c.axes[2]})` : '';
      const unit = c.euler.unit === 'deg' ? 'degrees' : 'radians';
      field.about.textContent = `${c.title}. ${c.euler.product}; ${c.handedness}-handed${axes}; in ${unit}.`;
    } else if (field.id === 'tool_quat') {
      const c = byName[field.select.value];
      field.about.textContent = `${c.title}. ${c.describe.split('\n').find((l) => l.includes('quaternion:')).trim()}.`;
    } else if (field.id === 'euler') {
      field.about.textContent = seqs[`euler:${field.select.value}`].text + '.';
    }
  };
  for (const field of fields) {
    $('fields').append(field.box);
    describe(field);
    if (field.select) {
      field.select.addEventListener('change', () => {
        field.build();
        describe(field);
        if (state.source === field.id) state.source = null;
        refresh('nearest');
      });
    }
  }
  return fields;
}

// -- the sliders ---------------------------------------------------------------------------

const sliders = [];

function buildSliders(info) {
  const sel = $('slider-seq');
  for (const s of info.sequences) sel.append(option(s.name.slice(6), `${s.name.slice(6)}: ${s.text}`));
  sel.value = 'ZYX';
  for (let k = 0; k < 3; k++) {
    const input = make('input', { type: 'range', min: -180, max: 180, step: 1, value: 0, id: `slider-${k}` });
    const out = make('output', { id: `slider-${k}-value` });
    const name = make('span', { className: 'name' });
    input.addEventListener('input', fromSliders);
    $('sliders').append(make('div', { className: `slider s${k}` }, name, input, out));
    sliders.push({ input, out, name });
  }
  sel.addEventListener('change', () => refresh('fresh'));
  $('show-rings').addEventListener('change', () => view.setRings($('show-rings').checked, state.last && state.last.gimbal));
}

function showGimbal(g, given) {
  g.angles.forEach((a, k) => {
    if (!given) sliders[k].input.value = String(a);
    sliders[k].out.value = `${fmt(a)}\u00b0`;
    sliders[k].name.textContent = g.labels[k];
  });
  const lamp = $('lock');
  lamp.dataset.state = g.locked ? 'locked' : g.near ? 'near' : 'free';
  lamp.dataset.distance = String(g.distance);
  const away = `${fmt(g.distance)}\u00b0 from the lock`;
  $('lock-text').textContent = g.locked
    ? `GIMBAL LOCK (${g.seq}): ${g.labels[0]} and ${g.labels[2]} turn about one axis`
    : g.near ? `near gimbal lock: ${away}` : `no gimbal lock: ${away}`;
}

// -- converting ----------------------------------------------------------------------------

let fields = [];
let view = null;
let interpView = null;

function outputs() {
  const reps = new Set(fields.map((f) => f.rep()));
  for (const s of state.info.sequences) reps.add(s.name);
  return [...reps];
}

function sliderAngles() { return sliders.map((s) => s.input.value); }

async function update(input, source, mode) {
  const asked = ++state.asked;
  // a slider the user moves after this was asked keeps its value: this answer is older
  const moves = state.sliderMoves;
  // what each field showed when asked: a select may change before the answer comes
  const reps = new Map(fields.map((f) => [f.id, f.rep()]));
  setBusy(+1);
  try {
    const answer = await call('/api/convert', {
      input, outputs: outputs(), degrees: degrees(), view: $('view').value,
      gimbal: { seq: $('slider-seq').value, angles: sliderAngles(), mode },
    });
    if (asked > state.shown) {
      if (answer.ok) {
        Object.assign(state, { shown: asked, input, source, last: answer.data, lastReps: reps });
        render(answer.data, source, mode === 'given' || moves !== state.sliderMoves, reps);
      } else if (source && source !== 'sliders') {
        fields.find((f) => f.id === source).mark(answer.data.error, answer.data.index);
      }
    }
  } finally {
    setBusy(-1);
    document.body.dataset.updates = String(Number(document.body.dataset.updates) + 1);
  }
}

function render(data, source, given, reps) {
  for (const field of fields) {
    if (reps.get(field.id) !== field.rep()) continue;  // its select changed: a newer answer is coming
    const out = data.outputs[field.rep()];
    if (field.id !== source) field.show(out.values);
    field.clear();
    field.unit.textContent = out.unit ? ` (${out.unit === 'deg' ? 'degrees' : 'radians'})` : '';
    field.roundtrip.textContent = `round trip ${out.roundtrip.toFixed(2)} eps`;
    field.lock.textContent = out.locked ? 'gimbal lock: the third angle is set to 0' : '';
    field.note.textContent = field.id === source ? data.note : '';
  }
  const rows = state.info.sequences.map((s) => {
    const out = data.outputs[s.name];
    const tr = make('tr', {}, make('td', { textContent: s.name.slice(6) }),
      make('td', { textContent: out.values.map(fmt).join(', ') }),
      make('td', { className: 'lock', textContent: out.locked ? 'GIMBAL LOCK' : '' }));
    tr.dataset.seq = s.name.slice(6);
    return tr;
  });
  $('sequence-table').tBodies[0].replaceChildren(...rows);
  const unit = unitName(degrees() ? 'deg' : 'rad');
  $('view-text').textContent = `World axes: ${data.view.text}. Rotation angle ${fmt(data.angle)} ${unit}.`;
  showGimbal(data.gimbal, given);
  view.update(data.view, data.gimbal);
}

function fromField(field) {
  update({ rep: field.rep(), values: field.values(), degrees: degrees() }, field.id, 'nearest');
}

function fromSliders() {
  state.sliderMoves += 1;
  update({ rep: `euler:${$('slider-seq').value}`, values: sliderAngles(), degrees: true }, 'sliders', 'given');
}

function refresh(mode) { return update(state.input, state.source === 'sliders' ? null : state.source, mode); }

// -- interpolation ---------------------------------------------------------------------------

function endOf(key) {
  return {
    rep: $(`${key}-rep`).value, degrees: degrees(),
    values: $(`${key}-values`).value.split(/[\s,]+/).filter((s) => s.length > 0),
  };
}

async function interpolate() {
  const asked = ++state.interpAsked;
  setBusy(+1);
  try {
    const answer = await call('/api/interpolate', {
      a: endOf('a'), b: endOf('b'), seq: $('interp-seq').value, t: Number($('t').value), samples: SAMPLES,
      degrees: degrees(), view: $('view').value,
    });
    if (asked > state.interpShown) {
      const error = answer.ok ? '' : answer.data.error;
      $('interp-error').textContent = error;
      $('a-values').classList.toggle('bad', /^a[:.]/.test(error));
      $('b-values').classList.toggle('bad', /^b[:.]/.test(error));
      if (answer.ok) {
        state.interpShown = asked;
        renderInterp(answer.data);
      }
    }
  } finally {
    setBusy(-1);
    document.body.dataset.updates = String(Number(document.body.dataset.updates) + 1);
  }
}

function renderInterp(data) {
  state.lastInterp = data;
  const unit = unitName(data.unit);
  $('t-value').value = fmt(data.t);
  $('euler-caption').textContent = data.methods[2].name;
  const rows = data.methods.map((m, k) => {
    const tr = make('tr', { id: `interp-row-${k}` },
      make('td', { textContent: m.name }),
      make('td', { className: 'quat', textContent: m.quat.map(fmt).join(', ') }),
      make('td', { className: 'euler', textContent: m.euler.map(fmt).join(', ') }),
      make('td', { className: 'length', textContent: `${fmt(m.length)} ${unit}` }),
      make('td', { className: 'from-short', textContent: `${fmt(m.from_short)} ${unit}` }));
    tr.dataset.method = m.name;
    return tr;
  });
  $('interp-table').tBodies[0].replaceChildren(...rows);
  $('interp-text').textContent = `A and B are ${fmt(data.angle)} ${unit} apart. The curves are the paths of the ` +
    `model's nose from A (dark dot) to B (grey dot); the model is drawn at t. Path length: the angle turned along the way.`;
  interpView.update(data);
}

function buildInterpolation(info) {
  const reps = [...info.fixed.map((r) => r.name), ...info.sequences.map((s) => s.name),
    ...info.conventions.filter((c) => c.euler).map((c) => c.name)];
  for (const key of ['a', 'b']) {
    const sel = $(`${key}-rep`);
    for (const r of reps) sel.append(option(r, r));
    sel.value = 'euler:ZYX';
    sel.addEventListener('change', interpolate);
    $(`${key}-values`).addEventListener('input', interpolate);
    $(`${key}-current`).addEventListener('click', () => {
      sel.value = 'quat';
      $(`${key}-values`).value = state.last.quat.map(String).join(', ');
      interpolate();
    });
  }
  const seq = $('interp-seq');
  for (const s of info.sequences) seq.append(option(s.name.slice(6), s.name.slice(6)));
  seq.value = 'ZYX';
  seq.addEventListener('change', interpolate);
  $('t').addEventListener('input', interpolate);
}

// -- start -----------------------------------------------------------------------------------

async function start() {
  const answer = await call('/api/info');
  if (!answer.ok) {
    document.body.prepend(make('p', { className: 'error', textContent: answer.data.error }));
    return;
  }
  const info = answer.data;
  state.info = info;
  $('conventions-text').textContent = info.conventions_text;
  $('version').textContent = info.version;
  for (const name of info.views) $('view').append(option(name, name));
  fields = buildFields(info);
  buildSliders(info);
  buildInterpolation(info);
  view = new MainView($('view3d'));
  interpView = new InterpView($('interp3d'));
  $('unit').addEventListener('change', () => {
    state.source = null;
    refresh('nearest');
    interpolate();
  });
  $('digits').addEventListener('change', () => {
    if (state.last) render(state.last, state.source, true, state.lastReps);
    if (state.lastInterp) renderInterp(state.lastInterp);
  });
  $('view').addEventListener('change', () => { refresh('nearest'); interpolate(); });
  await Promise.all([
    update({ rep: 'euler:ZYX', values: ['30', '20', '10'], degrees: true }, null, 'fresh'),
    interpolate(),
  ]);
  document.body.dataset.ready = '1';
}

start();
