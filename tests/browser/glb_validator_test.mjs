// The GLB answer (POST /v1/vertex-colors as model/gltf-binary; here the CLI's -o OUT.glb,
// the same code) through the Khronos glTF Validator: no errors, no warnings, no infos, for
// every scene given.
//   node glb_validator_test.mjs --npm DIR --lightcast CLI --work DIR SCENE.json...
import fs from 'node:fs';
import path from 'node:path';
import { baseName, check, finish, npmRequire, parseArgs, vertexColors } from './lib.mjs';

const { options, scenes } = parseArgs(process.argv.slice(2));
const validator = npmRequire(options.npm)('gltf-validator');
console.log(`gltf-validator ${validator.version()}`);
check(scenes.length > 0, 'no scenes given');

for (const scene of scenes) {
  const name = baseName(scene);
  const out = path.join(options.work, `${name}.glb`);
  const bytes = vertexColors(options.lightcast, scene, out);
  const report = await validator.validateBytes(new Uint8Array(bytes), {
    uri: `${name}.glb`,
    maxIssues: 100,
    format: 'glb',
  });
  fs.writeFileSync(path.join(options.work, `${name}.validator.json`), JSON.stringify(report, null, 2));
  const { numErrors, numWarnings, numInfos, numHints, messages } = report.issues;
  for (const m of messages) console.log(`  ${name}: [${m.severity}] ${m.code} ${m.pointer ?? ''}: ${m.message}`);
  const info = report.info ?? {};
  console.log(`${name}: ${bytes.length} bytes; ${numErrors} errors, ${numWarnings} warnings, ` +
              `${numInfos} infos, ${numHints} hints; ${info.drawCallCount} draw calls, ` +
              `${info.totalVertexCount} vertices, ${info.totalTriangleCount} triangles`);
  check(numErrors === 0, `${name}: ${numErrors} errors`);
  check(numWarnings === 0, `${name}: ${numWarnings} warnings`);
  check(numInfos === 0, `${name}: ${numInfos} infos`);
  check((info.extensionsUsed ?? []).includes('KHR_materials_unlit'),
        `${name}: KHR_materials_unlit not used`);
  check(info.totalTriangleCount > 0, `${name}: no triangles`);
}
finish('glb_validator');
