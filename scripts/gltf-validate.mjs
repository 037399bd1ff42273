// Run the Khronos glTF validator (node_modules/gltf-validator) on the files given and print
// one JSON report per line: {"file", "errors", "warnings", "infos", "hints", "messages": [first 20
// errors and warnings], "notes": [first 20 infos and hints]}.
// External resources are read only from inside each file's own folder.
// Used by the test suite (tests/gltf_tools.py); install with `make setup`.
import fs from "node:fs";
import path from "node:path";
import validator from "gltf-validator";

function describe(m) {
  return `${m.severity} ${m.code} ${m.pointer ?? ""}: ${m.message}`;
}

async function report(file) {
  const folder = path.resolve(path.dirname(file));
  const result = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
    uri: path.basename(file),
    maxIssues: 0,
    externalResourceFunction: async (uri) => {
      const target = path.resolve(folder, decodeURIComponent(uri));
      if (!target.startsWith(folder + path.sep)) throw new Error(`${uri} leaves the folder`);
      return new Uint8Array(fs.readFileSync(target));
    },
  });
  const issues = result.issues;
  return {
    file,
    errors: issues.numErrors,
    warnings: issues.numWarnings,
    infos: issues.numInfos,
    hints: issues.numHints,
    messages: issues.messages.filter((m) => m.severity <= 1).slice(0, 20).map(describe),
    notes: issues.messages.filter((m) => m.severity > 1).slice(0, 20).map(describe),
  };
}

for (const file of process.argv.slice(2)) {
  console.log(JSON.stringify(await report(file)));
}
