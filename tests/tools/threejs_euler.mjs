// Reads JSON [[order, x, y, z], ...] on stdin and prints as JSON, for each item, the
// quaternion (x, y, z, w) of three.js's new Euler(x, y, z, order) and the Euler angles
// three.js recovers from that quaternion in the same order.
import { run } from "./three_run.mjs";

await run((THREE, [order, x, y, z]) => {
  const q = new THREE.Quaternion().setFromEuler(new THREE.Euler(x, y, z, order));
  const back = new THREE.Euler().setFromQuaternion(q, order);
  return { quat_xyzw: [q.x, q.y, q.z, q.w], euler: [back.x, back.y, back.z] };
});
