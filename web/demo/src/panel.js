// The options panel: builds labelled inputs and reads their values.
export class Panel {
  constructor(form) {
    this.form = form;
    this.inputs = new Map();
    form.addEventListener('submit', (e) => e.preventDefault());
  }

  #row(label, input, wide = false) {
    input.name = label;
    input.id = `opt-${label.replace(/\W+/g, '-')}`;
    const l = document.createElement('label');
    l.htmlFor = input.id;
    l.textContent = label;
    if (wide) {
      l.className = 'wide';
      l.prepend(input);
      this.form.append(l);
    } else {
      this.form.append(l, input);
    }
    this.inputs.set(label, input);
    return input;
  }

  select(label, choices, value) {
    const s = document.createElement('select');
    for (const c of choices) s.append(new Option(c, c, c === value, c === value));
    return this.#row(label, s);
  }

  number(label, value, { min, max, step = 1 } = {}) {
    const i = document.createElement('input');
    Object.assign(i, { type: 'number', value: String(value), step: String(step) });
    if (min !== undefined) i.min = String(min);
    if (max !== undefined) i.max = String(max);
    return this.#row(label, i);
  }

  checkbox(label, checked) {
    const i = document.createElement('input');
    Object.assign(i, { type: 'checkbox', checked });
    return this.#row(label, i, true);
  }

  button(label, onClick) {
    const b = document.createElement('button');
    b.type = 'button';
    b.textContent = label;
    b.className = 'wide';
    b.addEventListener('click', onClick);
    this.form.append(b);
    return b;
  }

  /** Calls `f(label)` when the input `label` changes. */
  onChange(f) {
    this.form.addEventListener('change', (e) => this.inputs.has(e.target.name) && f(e.target.name));
  }

  /** Hides an input that the scene does not use (and its label). */
  hide(label) {
    const i = this.inputs.get(label);
    i.hidden = true;
    i.disabled = true;
    const l = this.form.querySelector(`label[for="${i.id}"]`);
    if (l) l.hidden = true;
  }

  /** A line of text across the panel. */
  note(text) {
    const p = document.createElement('p');
    p.className = 'wide note';
    p.textContent = text;
    this.form.append(p);
    return p;
  }

  /** The value of an input: a number, a boolean or a string. */
  value(label) {
    const i = this.inputs.get(label);
    if (i.type === 'checkbox') return i.checked;
    if (i.type === 'number') return Number(i.value);
    return i.value;
  }
}
