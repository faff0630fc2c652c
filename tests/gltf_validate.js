// Runs the Khronos glTF-Validator (npm package gltf-validator) on one .glb and prints its report as JSON on
// stdout (the test test_obj_gltf.cpp reads issues.numErrors, numWarnings, numInfos and the messages).
//
//   node tests/gltf_validate.js VALIDATOR_DIR FILE.glb
//
// VALIDATOR_DIR is the package's folder (…/node_modules/gltf-validator). Exit 0 with the report, 2 when the
// validator could not run (arguments, module, unreadable file, rejected input).
'use strict';
const fs = require('fs');
const path = require('path');
if (process.argv.length !== 4) {
    console.error('usage: node gltf_validate.js VALIDATOR_DIR FILE.glb');
    process.exit(2);
}
let validator;
try {
    validator = require(path.resolve(process.argv[2]));
} catch (e) {
    console.error('gltf_validate.js: cannot load ' + process.argv[2] + ': ' + e.message);
    process.exit(2);
}
const file = process.argv[3];
const bytes = new Uint8Array(fs.readFileSync(file));
validator.validateBytes(bytes, {uri: path.basename(file), maxIssues: 1000})
    .then((report) => {
        process.stdout.write(JSON.stringify(report, null, 1) + '\n');
    }, (err) => {
        console.error('gltf_validate.js: validator rejected ' + file + ': ' + err);
        process.exit(2);
    });
