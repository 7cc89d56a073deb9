// percept.js: what the agent perceives, for drawing: parses the `see` and `sense_body` texts of
// a human session's percept, places each seen object in the attack frame with its probability
// circle, and remembers objects out of view at their last seen place (ghosts). No DOM here:
// tests/browser/percept.test.mjs runs it under Node.
'use strict';

const TLPercept = (() => {
  /**
   * Parses an S-expression (`(see 41 ((b) 8.1 -3) ...)`) into nested arrays of atoms.
   * Quoted strings stay atoms with their quotes (`"Opponents"`).
   */
  function parseSexp(text) {
    const stack = [[]];
    let i = 0;
    while (i < text.length) {
      const c = text[i];
      if (c === '(') { stack.push([]); i++; }
      else if (c === ')') {
        if (stack.length < 2) throw new Error(`unbalanced ')' at ${i}`);
        const done = stack.pop();
        stack[stack.length - 1].push(done);
        i++;
      } else if (c === '"') {
        const end = text.indexOf('"', i + 1);
        if (end < 0) throw new Error(`unterminated string at ${i}`);
        stack[stack.length - 1].push(text.slice(i, end + 1));
        i = end + 1;
      } else if (c === ' ' || c === '\t' || c === '\n' || c === '\r') { i++; }
      else {
        let j = i;
        while (j < text.length && !' \t\n\r()"'.includes(text[j])) j++;
        stack[stack.length - 1].push(text.slice(i, j));
        i = j;
      }
    }
    if (stack.length !== 1) throw new Error('unbalanced "("');
    return stack[0][0];
  }

  const unquote = (s) => (typeof s === 'string' && s.startsWith('"') ? s.slice(1, -1) : s);

  /**
   * The ball and players of a `see` text: `{time, objects: [{kind, team, unum, goalie, felt,
   * dist_m, dir_deg}]}`. `kind` is `ball` or `player`; `dir_deg` is the server's direction
   * relative to the view line, positive clockwise (to the right). Flags, goals and lines are
   * left out (the field is drawn whole). Low-quality entries without a distance are skipped.
   */
  function parseSee(text) {
    const sexp = parseSexp(text);
    if (!Array.isArray(sexp) || sexp[0] !== 'see') throw new Error(`not a see message: ${text.slice(0, 40)}`);
    const out = { time: Number(sexp[1]), objects: [] };
    for (const entry of sexp.slice(2)) {
      if (!Array.isArray(entry) || !Array.isArray(entry[0]) || entry.length < 3) continue;
      const name = entry[0];
      const dist = Number(entry[1]);
      const dir = Number(entry[2]);
      if (!Number.isFinite(dist) || !Number.isFinite(dir)) continue;
      const head = name[0];
      if (head === 'b' || head === 'B') {
        out.objects.push({ kind: 'ball', team: null, unum: null, goalie: false, felt: head === 'B', dist_m: dist, dir_deg: dir });
      } else if (head === 'p' || head === 'P') {
        const unum = name.length > 2 ? Number(name[2]) : null;
        out.objects.push({
          kind: 'player',
          team: name.length > 1 ? unquote(name[1]) : null,
          unum: Number.isFinite(unum) ? unum : null,
          goalie: name.includes('goalie'),
          felt: head === 'P',
          dist_m: dist,
          dir_deg: dir,
        });
      }
    }
    return out;
  }

  /** The `view_mode` of a `sense_body` text: `{quality, width}` (`high`, `normal`), or null. */
  function parseViewMode(text) {
    if (!text) return null;
    const m = /\(view_mode (\w+) (\w+)\)/.exec(text);
    return m ? { quality: m[1], width: m[2] } : null;
  }

  /** `stamina` and `speed` of a `sense_body` text, when present. */
  function parseBody(text) {
    if (!text) return {};
    const st = /\(stamina ([-\d.e]+) ([-\d.e]+)/.exec(text);
    const sp = /\(speed ([-\d.e]+) ([-\d.e]+)\)/.exec(text);
    return { stamina: st ? Number(st[1]) : null, speed: sp ? Number(sp[1]) : null };
  }

  /**
   * Radius (m) of the probability circle of an object printed at distance `dist_m`: the
   * object's own radius plus the half-width of the true distances that print as `dist_m`.
   * rcssserver prints `Q(exp(Q(ln d, q)), 0.1)` (VISION-NOTES.md, reference §6.3), so the true
   * distance lies within `D * exp(+-q/2)` (half-width `D * sinh(q/2)`) plus the final
   * 0.1 m rounding; the 1-degree rounding of the direction moves it sideways by at most
   * `D * tan(0.5 deg)`, which is smaller, so the larger of the two bounds the error.
   */
  function circleRadius(dist_m, objectRadius_m, vision) {
    const radial = dist_m * Math.sinh(vision.quantize_step / 2) + vision.print_step_m / 2;
    const lateral = dist_m * Math.tan((vision.dir_step_deg / 2) * Math.PI / 180);
    return objectRadius_m + Math.max(radial, lateral);
  }

  /**
   * Attack-frame position of an object seen at (`dist_m`, `dir_deg`) from a player at
   * (`x`, `y`) whose view line points at `angle_deg` (attack frame, counter-clockwise):
   * the server's directions are clockwise, hence `angle - dir`.
   */
  function place(x, y, angle_deg, dist_m, dir_deg) {
    const t = (angle_deg - dir_deg) * Math.PI / 180;
    return { x: x + dist_m * Math.cos(t), y: y + dist_m * Math.sin(t) };
  }

  /** `teammate`, `opponent` or `unknown` (team hidden, or a felt `(P)`). */
  function side(obj, ownTeam) {
    if (obj.kind === 'ball') return 'ball';
    if (obj.team === null) return 'unknown';
    return obj.team === ownTeam ? 'teammate' : 'opponent';
  }

  /** True when attack-frame point `p` is inside the view cone of the pose (strictly). */
  function inCone(pose, coneDeg, p) {
    const dx = p.x - pose.x;
    const dy = p.y - pose.y;
    if (dx === 0 && dy === 0) return false;
    let a = Math.atan2(dy, dx) * 180 / Math.PI - pose.angle_deg;
    a = ((a % 360) + 540) % 360 - 180;
    return Math.abs(a) < coneDeg / 2;
  }

  /** Same-kind sightings closer than this (m) are taken for the same object when unnumbered. */
  const MATCH_M = 5;

  /**
   * What the agent has seen so far: the latest see's objects (`current`) and every object no
   * longer seen at its last seen place (`ghosts`, with `seen_cycle`). A ghost inside the view
   * cone of a later see that does not show it is forgotten: the agent looked and it was gone.
   */
  class Memory {
    constructor(config) {
      this.vision = config.vision;
      this.ownTeam = config.own_team;
      this.forgetAfterCycles = config.forgetAfterCycles || 300;
      this.objects = new Map();
      this.anon = 0;
      this.lastSeeCycle = null;
      this.pose = null;
      this.coneDeg = config.vision.cone_deg.normal;
    }

    reset() {
      this.objects.clear();
      this.lastSeeCycle = null;
    }

    /** Takes one percept message (`type: percept`). */
    update(msg) {
      const a = msg.attributes || {};
      this.pose = { x: a.X, y: a.Y, angle_deg: a.Angle };
      const vm = parseViewMode(msg.sense_body);
      if (vm && this.vision.cone_deg[vm.width] !== undefined) this.coneDeg = this.vision.cone_deg[vm.width];
      if (msg.see) this.takeSee(msg.cycle, parseSee(msg.see));
      for (const [key, o] of this.objects) {
        if (msg.cycle - o.seen_cycle > this.forgetAfterCycles) this.objects.delete(key);
      }
    }

    takeSee(cycle, see) {
      const claimed = new Set();
      for (const s of see.objects) {
        const p = place(this.pose.x, this.pose.y, this.pose.angle_deg, s.dist_m, s.dir_deg);
        const kind = side(s, this.ownTeam);
        const radius = s.kind === 'ball' ? this.vision.ball_radius_m : this.vision.player_radius_m;
        let key = null;
        if (s.kind === 'ball') key = 'ball';
        else if (s.unum !== null) key = `${s.team}#${s.unum}`;
        // An unnumbered sighting continues the nearest unclaimed object of its kind nearby.
        let best = null;
        let bestD = MATCH_M;
        for (const [k, o] of this.objects) {
          if (claimed.has(k) || o.side !== kind || k === key) continue;
          if (key !== null && o.unum !== null) continue;
          const d = Math.hypot(o.x - p.x, o.y - p.y);
          if (d < bestD) { best = k; bestD = d; }
        }
        if (key === null) key = best !== null ? best : `anon-${++this.anon}`;
        else if (best !== null && this.objects.get(best).unum === null) this.objects.delete(best);
        claimed.add(key);
        const before = this.objects.get(key);
        this.objects.set(key, {
          key,
          side: kind,
          unum: s.unum !== null ? s.unum : before ? before.unum : null,
          goalie: s.goalie,
          felt: s.felt,
          x: p.x,
          y: p.y,
          dist_m: s.dist_m,
          r: circleRadius(s.dist_m, radius, this.vision),
          seen_cycle: cycle,
        });
      }
      for (const [k, o] of this.objects) {
        if (!claimed.has(k) && inCone(this.pose, this.coneDeg, o)) this.objects.delete(k);
      }
      this.lastSeeCycle = cycle;
    }

    /** Objects of the latest see. */
    current() {
      return [...this.objects.values()].filter((o) => o.seen_cycle === this.lastSeeCycle);
    }

    /** Objects not in the latest see, with their age in cycles at `cycle`. */
    ghosts(cycle) {
      return [...this.objects.values()]
        .filter((o) => o.seen_cycle !== this.lastSeeCycle)
        .map((o) => ({ ...o, age: cycle - o.seen_cycle }));
    }
  }

  return { parseSexp, parseSee, parseViewMode, parseBody, circleRadius, place, side, inCone, Memory };
})();

if (typeof module !== 'undefined') module.exports = TLPercept;
