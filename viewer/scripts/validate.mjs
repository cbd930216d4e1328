// @brief Validates a .glb with the Khronos glTF validator: prints the report (JSON) and exits
// non-zero when it has errors. Usage: node scripts/validate.mjs FILE.glb [--max-warnings N]
import { readFile } from 'node:fs/promises';
import validator from 'gltf-validator';

const args = process.argv.slice(2);
const file = args.find((a) => !a.startsWith('--'));
if (!file) {
  console.error('usage: node scripts/validate.mjs FILE.glb');
  process.exit(2);
}
const bytes = new Uint8Array(await readFile(file));
// A .glb from gears is self-contained: any external resource is itself a fault.
const report = await validator.validateBytes(bytes, {
  uri: file,
  maxIssues: 200,
  externalResourceFunction: (uri) => Promise.reject(new Error(`external resource ${uri}`)),
});
console.log(JSON.stringify(report, null, 2));
const { numErrors, numWarnings, numInfos } = report.issues;
console.error(`${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos`);
process.exit(numErrors > 0 ? 1 : 0);
