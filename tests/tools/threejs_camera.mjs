// Reads JSON [[px, py, pz, tx, ty, tz, ux, uy, uz, wx, wy, wz], ...] on stdin: a camera
// position, the target it looks at, its up vector and a world point. Prints as JSON, for
// each item, the pose three.js gives a PerspectiveCamera placed there by lookAt (its
// position and quaternion (x, y, z, w), camera to world), and the world point in camera
// coordinates (through camera.matrixWorldInverse, the view matrix).
import { run } from "./three_run.mjs";

await run((THREE, v) => {
  const camera = new THREE.PerspectiveCamera(50, 1, 0.1, 1000);
  camera.position.set(v[0], v[1], v[2]);
  camera.up.set(v[6], v[7], v[8]);
  camera.lookAt(v[3], v[4], v[5]);
  camera.updateMatrixWorld(true);
  const p = new THREE.Vector3(v[9], v[10], v[11]).applyMatrix4(camera.matrixWorldInverse);
  const q = camera.quaternion;
  return { position: camera.position.toArray(), quat_xyzw: [q.x, q.y, q.z, q.w], point: p.toArray() };
});
