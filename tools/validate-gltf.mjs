// Validates binary glTF files with the Khronos glTF validator (npm gltf-validator, in
// .node/ by tools/setup-node). Usage: node tools/validate-gltf.mjs FILE.glb...
// Prints each file's error and warning counts; exits 1 when any file has an error or a
// warning.
import { readFileSync } from "node:fs";
import { createRequire } from "node:module";

const require = createRequire(new URL("../.node/", import.meta.url));
const validator = require("gltf-validator");

let bad = 0;
for (const file of process.argv.slice(2)) {
  const report = await validator.validateBytes(new Uint8Array(readFileSync(file)), { uri: file });
  const { numErrors, numWarnings } = report.issues;
  if (numErrors > 0 || numWarnings > 0) {
    bad += 1;
    console.error(`${file}: ${numErrors} errors, ${numWarnings} warnings`);
    for (const m of report.issues.messages.slice(0, 5)) {
      console.error(`  ${m.code} at ${m.pointer ?? m.offset}: ${m.message}`);
    }
  }
}
const n = process.argv.length - 2;
console.log(`validate-gltf: ${n - bad} of ${n} files valid (Khronos glTF validator)`);
process.exit(bad > 0 ? 1 : 0);
