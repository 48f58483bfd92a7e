// Shared by the three.js test tools: imports three.js, reads a JSON list on stdin, maps
// each item through fn(THREE, item) and prints {version, results} as JSON.
// Exits with status 3 and a message when the 'three' package is not installed.
export async function run(fn) {
  let THREE;
  try {
    THREE = await import("three");
  } catch (err) {
    process.stderr.write("three.js is not installed: npm install --prefix tests/tools\n");
    process.exit(3);
  }
  const chunks = [];
  for await (const chunk of process.stdin) chunks.push(chunk);
  const results = JSON.parse(Buffer.concat(chunks).toString()).map((item) => fn(THREE, item));
  process.stdout.write(JSON.stringify({ version: THREE.REVISION, results }));
}
