// Validates a .glb or .gltf with the Khronos glTF-Validator (npm gltf-validator).
// usage: node validate.mjs FILE [--allow-infos]
// Prints the report's issue summary and every message; exits 0 only when the
// file has no errors, no warnings and (unless --allow-infos) no infos, 1 when it
// has some, 2 when it cannot be read.
import fs from 'node:fs';
import path from 'node:path';
import validator from 'gltf-validator';

const args = process.argv.slice(2);
const file = args.find((a) => !a.startsWith('--'));
const allowInfos = args.includes('--allow-infos');
if (!file) {
  console.error('usage: node validate.mjs FILE [--allow-infos]');
  process.exit(2);
}
let bytes;
try {
  bytes = new Uint8Array(fs.readFileSync(file));
} catch (e) {
  console.error(`validate.mjs: cannot read ${file}: ${e.message}`);
  process.exit(2);
}
const report = await validator.validateBytes(bytes, {
  uri: path.basename(file),
  maxIssues: 200,
  externalResourceFunction: (uri) =>
    new Promise((resolve, reject) => {
      const full = path.resolve(path.dirname(file), decodeURIComponent(uri));
      fs.readFile(full, (err, data) => (err ? reject(err.toString()) : resolve(new Uint8Array(data))));
    }),
});
const is = report.issues;
for (const m of is.messages) {
  const sev = ['error', 'warning', 'info', 'hint'][m.severity] ?? m.severity;
  console.log(`${sev}: ${m.code}: ${m.message} ${m.pointer ?? ''}`);
}
console.log(
  `gltf-validator ${report.validatorVersion}: ${file}: ${is.numErrors} errors, ${is.numWarnings} warnings, ` +
    `${is.numInfos} infos, ${is.numHints} hints`
);
const bad = is.numErrors > 0 || is.numWarnings > 0 || (!allowInfos && is.numInfos > 0);
process.exit(bad ? 1 : 0);
