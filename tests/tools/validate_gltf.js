// Validates glTF files with the Khronos glTF-Validator (npm package gltf-validator, installed by
// packaging/install-deps.sh). Usage: node validate_gltf.js VALIDATOR_DIR FILE...
// Prints each report's summary and issues; exits 1 when any file has errors or warnings.
const fs = require('fs');
const path = require('path');

const [validatorDir, ...files] = process.argv.slice(2);
if (!validatorDir || files.length === 0) {
  console.error('usage: node validate_gltf.js VALIDATOR_DIR FILE...');
  process.exit(2);
}
let validator;
try {
  validator = require(path.resolve(validatorDir));
} catch (e) {
  console.error(`cannot load gltf-validator from ${validatorDir}: run packaging/install-deps.sh (${e.message})`);
  process.exit(2);
}

(async () => {
  let failed = false;
  for (const file of files) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
      uri: path.basename(file),
      maxIssues: 50,
    });
    const { numErrors, numWarnings, numInfos, numHints } = report.issues;
    console.log(`${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos, ${numHints} hints; ` +
                `${report.info.drawCallCount} draw calls, ${report.info.totalVertexCount} vertices, ` +
                `${report.info.animationCount} animations, ${report.info.maxAttributes} max attributes`);
    for (const m of report.issues.messages) console.log(`  [${m.severity}] ${m.code} ${m.pointer || ''}: ${m.message}`);
    if (numErrors > 0 || numWarnings > 0) failed = true;
  }
  process.exit(failed ? 1 : 0);
})().catch((e) => {
  console.error(e);
  process.exit(2);
});
