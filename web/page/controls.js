// The operator's inputs: keyboard and the Gamepad API (standard mapping, as a DualShock 4 reports it), turned
// into a desired field (magnitude, azimuth in the x-y plane from +x, inclination towards +z) and an
// insertion speed.
const DEG = Math.PI / 180;
export const TURN_RATE = 60 * DEG;      // rad/s while a key is held or the stick is fully deflected
export const FIELD_STEP = 0.002;        // T per key press
export const MAX_FIELD = 0.08;          // T
export const INSERT_SPEED = 0.01;       // m/s, W / S
export const FAST_INSERT_SPEED = 0.03;  // m/s, with Shift, and the triggers fully pressed

// Standard-mapping indices (https://w3c.github.io/gamepad/#remapping).
const PAD = { cross: 0, square: 2, l1: 4, r1: 5, l2: 6, r2: 7, options: 9, up: 12, left: 14, right: 15 };

export class Controls {
  constructor(actions) {
    this.actions = actions;  // {pause, reset, camera(name), fluoro(), contrast(on)}
    this.held = new Set();
    this.magnitude = 0.02;
    this.azimuth = 0;
    this.inclination = 0;
    this.speed = 0;
    this.padButtons = [];
    this.padName = '';
    window.addEventListener('keydown', e => this.keydown(e));
    window.addEventListener('keyup', e => this.keyup(e));
    window.addEventListener('blur', () => { this.held.clear(); this.actions.contrast(false); });
  }

  // Starts from the simulation's field.
  setField(b) {
    const m = Math.hypot(b[0], b[1], b[2]);
    if (m > 0) {
      this.magnitude = m;
      this.azimuth = Math.atan2(b[1], b[0]);
      this.inclination = Math.asin(Math.max(-1, Math.min(1, b[2] / m)));
    }
  }

  field() {
    const c = Math.cos(this.inclination);
    return [this.magnitude * c * Math.cos(this.azimuth), this.magnitude * c * Math.sin(this.azimuth), this.magnitude * Math.sin(this.inclination)];
  }

  keydown(e) {
    if (e.target && (e.target.tagName === 'SELECT' || e.target.tagName === 'INPUT')) return;
    const k = e.key.length === 1 ? e.key.toLowerCase() : e.key;
    if (['ArrowLeft', 'ArrowRight', 'ArrowUp', 'ArrowDown', ' '].includes(k)) e.preventDefault();
    if (e.repeat) return;
    this.held.add(k);
    if (k === ' ') this.actions.pause();
    else if (k === 'r') this.actions.reset();
    else if (k === 'e') this.magnitude = Math.min(MAX_FIELD, this.magnitude + FIELD_STEP);
    else if (k === 'q') this.magnitude = Math.max(0, this.magnitude - FIELD_STEP);
    else if (k === 'c') this.actions.contrast(true);
    else if (k === 'f') this.actions.fluoro();
    else if (k === '1') this.actions.camera('ap');
    else if (k === '2') this.actions.camera('lateral');
    else if (k === '3') this.actions.camera('follow');
  }

  keyup(e) {
    const k = e.key.length === 1 ? e.key.toLowerCase() : e.key;
    this.held.delete(k);
    if (k === 'c') this.actions.contrast(false);
  }

  // Advances the held keys and the gamepad by `dt` seconds of wall time.
  update(dt) {
    const h = this.held;
    let daz = (h.has('ArrowLeft') ? 1 : 0) - (h.has('ArrowRight') ? 1 : 0);
    let dinc = (h.has('ArrowUp') ? 1 : 0) - (h.has('ArrowDown') ? 1 : 0);
    const fast = h.has('Shift');
    let speed = ((h.has('w') ? 1 : 0) - (h.has('s') ? 1 : 0)) * (fast ? FAST_INSERT_SPEED : INSERT_SPEED);
    const pad = [...(navigator.getGamepads ? navigator.getGamepads() : [])].find(p => p && p.connected);
    this.padName = pad ? pad.id : '';
    if (pad) {
      const dead = v => (Math.abs(v) < 0.15 ? 0 : v);
      daz -= dead(pad.axes[0] || 0);
      dinc -= dead(pad.axes[1] || 0);
      const value = i => (pad.buttons[i] ? pad.buttons[i].value : 0);
      const pressed = i => !!(pad.buttons[i] && pad.buttons[i].pressed);
      const trig = value(PAD.r2) - value(PAD.l2);
      if (Math.abs(trig) > 0.05) speed = trig * FAST_INSERT_SPEED;
      const edge = i => pressed(i) && !this.padButtons[i];
      if (edge(PAD.cross)) this.actions.pause();
      if (edge(PAD.options)) this.actions.reset();
      if (edge(PAD.r1)) this.magnitude = Math.min(MAX_FIELD, this.magnitude + FIELD_STEP);
      if (edge(PAD.l1)) this.magnitude = Math.max(0, this.magnitude - FIELD_STEP);
      if (edge(PAD.up)) this.actions.camera('ap');
      if (edge(PAD.left)) this.actions.camera('lateral');
      if (edge(PAD.right)) this.actions.camera('follow');
      if (pressed(PAD.square) !== !!this.padButtons[PAD.square]) this.actions.contrast(pressed(PAD.square));
      this.padButtons = pad.buttons.map(b => b.pressed);
    }
    this.azimuth += daz * TURN_RATE * dt;
    this.inclination = Math.max(-Math.PI / 2, Math.min(Math.PI / 2, this.inclination + dinc * TURN_RATE * dt));
    this.speed = speed;
  }
}
