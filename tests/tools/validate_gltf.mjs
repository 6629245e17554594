// Validates a .gltf/.glb with the Khronos glTF-Validator.
// Usage: node tests/tools/validate_gltf.mjs FILE
// Prints the validator's JSON report; exits 1 when it reports errors, 2 on bad usage or I/O.
// gltf-validator resolves from tests/tools/node_modules (npm install here) or NODE_PATH.
import { readFile } from 'node:fs/promises';
import { createRequire } from 'node:module';
import path from 'node:path';

const require = createRequire(import.meta.url);
const validator = require('gltf-validator');

const file = process.argv[2];
if (!file) {
  console.error('usage: node validate_gltf.mjs FILE.(gltf|glb)');
  process.exit(2);
}

const folder = path.dirname(path.resolve(file));
// External resources resolve relative to the validated file, and never outside its folder.
const externalResourceFunction = async (uri) => {
  const target = path.resolve(folder, decodeURIComponent(uri));
  if (path.relative(folder, target).startsWith('..')) throw new Error(`${uri}: outside ${folder}`);
  return new Uint8Array(await readFile(target));
};

try {
  const bytes = new Uint8Array(await readFile(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    externalResourceFunction,
    maxIssues: 0,
  });
  console.log(JSON.stringify(report, null, 2));
  process.exit(report.issues.numErrors > 0 ? 1 : 0);
} catch (error) {
  console.error(`${file}: ${error.message ?? error}`);
  process.exit(2);
}
