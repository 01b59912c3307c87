// Reference numbers for tests/unit/stereo/rig_test.cpp, computed with three.js's own
// StereoCamera (npm package "three"): run `npm install three@0.160.0 && node threejs_stereo.mjs`
// in a scratch folder. The test copies the printed numbers; nothing here runs in the suite.
import * as THREE from 'three';

function stereo(W, H, D, ipd, near, far, focus) {
  const cam = new THREE.PerspectiveCamera(2 * Math.atan(H / 2 / D) * 180 / Math.PI, W / H, near, far);
  cam.focus = focus;
  cam.position.set(0, 0, D);
  cam.updateMatrixWorld();
  cam.updateProjectionMatrix();
  const s = new THREE.StereoCamera();
  s.eyeSep = ipd;
  s.update(cam);
  const view = (c) => c.matrixWorld.clone().invert().elements;
  return {
    left: {projection: s.cameraL.projectionMatrix.elements, view: view(s.cameraL)},
    right: {projection: s.cameraR.projectionMatrix.elements, view: view(s.cameraR)},
  };
}

const fmt = (a) => '{' + Array.from(a).map((x) => x.toPrecision(17)).join(', ') + '}';
for (const [name, args] of [
  ['screen_focus', [0.6, 0.3375, 0.65, 0.063, 0.05, 100, 0.65]],
  ['focus_0_5', [0.6, 0.3375, 0.65, 0.063, 0.05, 100, 0.5]],
]) {
  const r = stereo(...args);
  console.log(`// ${name}: W, H, D, ipd, near, far, focus = ${args.join(', ')}`);
  for (const eye of ['left', 'right'])
    for (const m of ['projection', 'view'])
      console.log(`constexpr double k_${name}_${eye}_${m}[16] = ${fmt(r[eye][m])};`);
}
