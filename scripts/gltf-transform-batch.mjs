// Run several glTF-Transform CLI commands in one node process (the CLI's own program,
// from node_modules/@gltf-transform/cli, pinned in package.json): node start-up and the
// codecs' WebAssembly set-up are paid once instead of once a file.
//
// Usage: node scripts/gltf-transform-batch.mjs JOBS.json
//   JOBS.json: [["draco", "in.glb", "out.glb", {"option": value, ...}], ...], each one
//   `gltf-transform COMMAND IN OUT --option value` (options by their camelCase names,
//   e.g. {"level": "medium"}; the CLI's defaults for the rest). Exits non-zero, naming the job, at
//   the first that fails. Used by tests/compressed.py to make the Draco, meshopt and
//   quantized test files.
import fs from "node:fs";
import { program, programReady } from "@gltf-transform/cli";

const [jobsFile] = process.argv.slice(2);
if (!jobsFile) {
  process.stderr.write("usage: gltf-transform-batch.mjs JOBS.json\n");
  process.exit(2);
}
const jobs = JSON.parse(fs.readFileSync(jobsFile, "utf8"));
program.disableGlobalOption("--silent");
await programReady;
for (const job of jobs) {
  try {
    await program.exec(job.slice(0, 3), job[3] || {});
  } catch (error) {
    process.stderr.write(`gltf-transform ${job.slice(0, 3).join(" ")}: ${error.message}\n`);
    process.exit(1);
  }
  if (!fs.existsSync(job[2])) {
    process.stderr.write(`gltf-transform ${job.slice(0, 3).join(" ")}: wrote no ${job[2]}\n`);
    process.exit(1);
  }
}
