// percept.test.mjs: unit checks of viewer/web/percept.js (see parsing, probability circles,
// placement, ghosts) with values computed by hand; runs under Node, no browser.
import test from 'node:test';
import assert from 'node:assert/strict';
import { createRequire } from 'node:module';

const require = createRequire(import.meta.url);
const P = require('../../viewer/web/percept.js');

const VISION = {
  cone_deg: { narrow: 60, normal: 120, wide: 180 },
  visible_distance_m: 3,
  quantize_step: 0.1,
  print_step_m: 0.1,
  dir_step_deg: 1,
  ball_radius_m: 0.085,
  player_radius_m: 0.3,
  pitch_m: [105, 68],
  goal_width_m: 14.02,
};

const close = (a, b, eps = 1e-9) => assert.ok(Math.abs(a - b) < eps, `${a} != ${b}`);

test('see: ball, numbered, team-only, felt players; flags and lines skipped', () => {
  const see = P.parseSee('(see 41 ((f c) 31.5 -12) ((g r) 60.3 2) ((b) 8.1 -3 0 0) ((p "Opponents" 3 goalie) 20.1 5 0 0 170 170) ((p "Touchline") 44.7 -20) ((P) 1.2 150) ((B) 2.5 -120) ((l r) 50.2 -80))');
  assert.equal(see.time, 41);
  assert.deepEqual(see.objects.map((o) => [o.kind, o.team, o.unum, o.goalie, o.felt, o.dist_m, o.dir_deg]), [
    ['ball', null, null, false, false, 8.1, -3],
    ['player', 'Opponents', 3, true, false, 20.1, 5],
    ['player', 'Touchline', null, false, false, 44.7, -20],
    ['player', null, null, false, true, 1.2, 150],
    ['ball', null, null, false, true, 2.5, -120],
  ]);
  assert.equal(P.side(see.objects[1], 'Touchline'), 'opponent');
  assert.equal(P.side(see.objects[2], 'Touchline'), 'teammate');
  assert.equal(P.side(see.objects[3], 'Touchline'), 'unknown');
});

test('sense_body view mode and stamina', () => {
  const sb = '(sense_body 0 (view_mode high normal) (stamina 8000 1 130600) (speed 0 0) (head_angle 0))';
  assert.deepEqual(P.parseViewMode(sb), { quality: 'high', width: 'normal' });
  assert.deepEqual(P.parseBody(sb), { stamina: 8000, speed: 0 });
});

test('probability circle: object radius + D sinh(q/2) + 0.05', () => {
  // D = 10: 10 * sinh(0.05) = 0.500208...; + 0.05 rounding; lateral 10 tan(0.5 deg) = 0.0873 is smaller.
  close(P.circleRadius(10, 0.085, VISION), 0.085 + 10 * Math.sinh(0.05) + 0.05);
  close(P.circleRadius(10, 0.085, VISION), 0.6352084, 1e-6);
  close(P.circleRadius(0, 0.3, VISION), 0.35);
});

test('placement: the server direction is clockwise, the attack frame counter-clockwise', () => {
  // Facing +x (Angle 0), an object 10 m away at server direction +90 (to the right) is at y = -10.
  const p = P.place(1, 2, 0, 10, 90);
  close(p.x, 1);
  close(p.y, -8);
  const q = P.place(0, 0, 90, 5, 0);
  close(q.x, 0);
  close(q.y, 5);
  assert.equal(P.inCone({ x: 0, y: 0, angle_deg: 0 }, 120, { x: 10, y: 5 }), true);
  assert.equal(P.inCone({ x: 0, y: 0, angle_deg: 0 }, 120, { x: -1, y: 5 }), false);
});

test('memory: an object out of view stays as a ghost; one that should be in view and is not is forgotten', () => {
  const m = new P.Memory({ vision: VISION, own_team: 'Touchline' });
  const msg = (cycle, angle, see) => ({
    cycle,
    attributes: { X: 0, Y: 0, Angle: angle },
    see,
    sense_body: '(sense_body 0 (view_mode high normal))',
  });
  m.update(msg(1, 0, '(see 1 ((b) 10 0) ((p "Opponents" 2) 20 -30))'));
  assert.deepEqual(m.current().map((o) => o.key).sort(), ['Opponents#2', 'ball']);
  const ball = m.current().find((o) => o.key === 'ball');
  close(ball.x, 10);
  close(ball.y, 0);
  // Turned around: neither is in the cone, both are ghosts aged 4 cycles at cycle 5.
  m.update(msg(3, 180, '(see 3 ((p "Opponents" 5) 30 10))'));
  m.update(msg(5, 180, null));
  const ghosts = m.ghosts(5);
  assert.deepEqual(ghosts.map((g) => [g.key, g.age]).sort(), [['Opponents#2', 4], ['ball', 4]]);
  // Looking back without the ball in sight: the ball's ghost is forgotten, the opponent moved.
  m.update(msg(7, 0, '(see 7 ((p "Opponents" 2) 18 -30))'));
  assert.deepEqual([...m.objects.keys()].sort(), ['Opponents#2', 'Opponents#5']);
  close(m.objects.get('Opponents#2').dist_m, 18);
});

test('memory: an unnumbered sighting continues the nearest object of its side', () => {
  const m = new P.Memory({ vision: VISION, own_team: 'Touchline' });
  const base = { attributes: { X: 0, Y: 0, Angle: 0 }, sense_body: null };
  m.update({ ...base, cycle: 1, see: '(see 1 ((p "Opponents" 7) 20 0))' });
  m.update({ ...base, cycle: 3, see: '(see 3 ((p "Opponents") 21 0))' });
  assert.deepEqual([...m.objects.keys()], ['Opponents#7']);
  assert.equal(m.objects.get('Opponents#7').unum, 7);
  assert.equal(m.objects.get('Opponents#7').seen_cycle, 3);
});
