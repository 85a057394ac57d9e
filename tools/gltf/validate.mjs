// Runs the Khronos glTF validator on every .glb/.gltf given (files or folders, searched
// recursively) and prints one line per file. Exits 1 if any file has an error (or none
// was found), 0 otherwise. Usage: node validate.mjs [--json] PATH...
import fs from 'node:fs';
import path from 'node:path';
import validator from 'gltf-validator';

const args = process.argv.slice(2);
const json = args.includes('--json');
const roots = args.filter((a) => a !== '--json');

function collect(p, out) {
  const st = fs.statSync(p);
  if (st.isDirectory()) {
    for (const e of fs.readdirSync(p).sort()) collect(path.join(p, e), out);
  } else if (/\.(glb|gltf)$/i.test(p)) {
    out.push(p);
  }
  return out;
}

const files = roots.flatMap((r) => collect(r, []));
if (files.length === 0) {
  console.error('validate.mjs: no .glb or .gltf files in', roots.join(' '));
  process.exit(1);
}
let failed = 0;
const results = [];
for (const file of files) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: file,
    maxIssues: 100,
    externalResourceFunction: (uri) =>
      Promise.resolve(new Uint8Array(fs.readFileSync(path.join(path.dirname(file), decodeURIComponent(uri))))),
  });
  const { numErrors, numWarnings, numInfos, messages } = report.issues;
  if (numErrors > 0) failed += 1;
  results.push({ file, errors: numErrors, warnings: numWarnings, infos: numInfos });
  if (!json) {
    console.log(`${numErrors > 0 ? 'FAIL' : 'ok  '} ${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos`);
    for (const m of messages.filter((m) => m.severity <= 1).slice(0, 10)) {
      console.log(`     ${m.severity === 0 ? 'error' : 'warning'} ${m.code} at ${m.pointer ?? ''}: ${m.message}`);
    }
  }
}
if (json) console.log(JSON.stringify({ files: results, failed }, null, 2));
else console.log(`${files.length} files validated: ${files.length - failed} passed, ${failed} failed`);
process.exit(failed > 0 ? 1 : 0);
