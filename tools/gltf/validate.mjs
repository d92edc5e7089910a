// validate.mjs — run the Khronos glTF-Validator (npm gltf-validator, pinned in
// package-lock.json) on one .gltf/.glb file: prints the report's issues (errors, warnings,
// infos, hints) and a count line, exits 1 on any error, 2 on a usage or load failure.
// Used by tests/export (ctest) on gonio's glTF export: `node tools/gltf/validate.mjs FILE`.
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import validator from 'gltf-validator';

const file = process.argv[2];
if (!file || process.argv.length > 3) {
  console.error('usage: node validate.mjs FILE.gltf');
  process.exit(2);
}

let bytes;
try {
  bytes = new Uint8Array(await readFile(file));
} catch (err) {
  console.error(`${file}: cannot read: ${err.message}`);
  process.exit(2);
}

const names = ['error', 'warning', 'info', 'hint'];
let report;
try {
  report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0, // no limit
    externalResourceFunction: (uri) =>
      readFile(path.resolve(path.dirname(file), decodeURIComponent(uri))).then(
        (b) => new Uint8Array(b)),
  });
} catch (err) {
  console.error(`${file}: validator refused the input: ${err}`);
  process.exit(2);
}

const issues = report.issues;
for (const m of issues.messages) {
  console.log(`${names[m.severity] ?? m.severity}: ${m.code}: ${m.message}` +
              (m.pointer ? ` (${m.pointer})` : ''));
}
console.log(`${file}: glTF-Validator ${report.validatorVersion}: ${issues.numErrors} errors, ` +
            `${issues.numWarnings} warnings, ${issues.numInfos} infos, ${issues.numHints} hints`);
process.exit(issues.numErrors > 0 ? 1 : 0);
