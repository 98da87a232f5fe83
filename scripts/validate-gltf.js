// Validates glTF files with the Khronos glTF validator (npm `gltf-validator`); exits 1 on any
// error. External buffers and images are read beside each file.
//
//     npm install --prefix /tmp/gv gltf-validator
//     NODE_PATH=/tmp/gv/node_modules node scripts/validate-gltf.js tests/gltf/*.glb tests/gltf/scene.gltf

const fs = require('fs'), path = require('path'), validator = require('gltf-validator');
(async () => {
  let bad = 0;
  for (const f of process.argv.slice(2)) {
    const dir = path.dirname(f);
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(f)), {
      uri: path.basename(f),
      externalResourceFunction: (uri) => new Promise((ok, no) => {
        try { ok(new Uint8Array(fs.readFileSync(path.join(dir, decodeURIComponent(uri))))); } catch (e) { no(e.toString()); }
      }),
    });
    const i = report.issues;
    console.log(`${path.basename(f)}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints`);
    for (const m of i.messages.filter(m => m.severity <= 1)) console.log(`  ${m.code}: ${m.message} ${m.pointer || ''}`);
    bad += i.numErrors;
  }
  process.exit(bad ? 1 : 0);
})();
