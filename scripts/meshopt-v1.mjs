// KHR_meshopt_compression test material, made by meshoptimizer's own encoder and decoder
// (node_modules/meshoptimizer, pinned in package.json): the second opinion on
// skinrender's decoding of the attribute codec's version 1 and the COLOR filter.
//
// Usage:
//   node scripts/meshopt-v1.mjs khr IN.glb OUT.glb [IN.glb OUT.glb ...]
//     IN.glb: a file glTF-Transform compressed with EXT_meshopt_compression; OUT.glb: the
//     same file under KHR_meshopt_compression, every ATTRIBUTES stream decoded and
//     encoded again in version 1 (the same bytes once decoded; filters kept).
//   node scripts/meshopt-v1.mjs streams OUT_DIR
//     Attribute streams in version 1 (encoder levels 0 to 3, several strides, data that
//     calls for each lane control and channel mode) and COLOR-filtered ones; for each,
//     NAME.stream (the encoded bytes), NAME.decoded (what meshoptimizer's decoder gives,
//     filter applied) and an entry in OUT_DIR/streams.json: {name, count, stride,
//     filter}.
import fs from "node:fs";
import path from "node:path";
import { MeshoptDecoder, MeshoptEncoder } from "meshoptimizer";

const EXT = "EXT_meshopt_compression";
const KHR = "KHR_meshopt_compression";

function readGlb(file) {
  const data = fs.readFileSync(file);
  let offset = 12;
  let json = null;
  let bin = Buffer.alloc(0);
  while (offset < data.length) {
    const length = data.readUInt32LE(offset);
    const type = data.readUInt32LE(offset + 4);
    const chunk = data.subarray(offset + 8, offset + 8 + length);
    if (type === 0x4e4f534a) json = JSON.parse(chunk.toString("utf8"));
    else if (type === 0x004e4942) bin = Buffer.from(chunk);
    offset += 8 + length;
  }
  return { json, bin };
}

function writeGlb(file, json, bin) {
  const pad = (buffer, byte) => Buffer.concat([buffer, Buffer.alloc((4 - (buffer.length % 4)) % 4, byte)]);
  const text = pad(Buffer.from(JSON.stringify(json), "utf8"), 0x20);
  const body = pad(bin, 0);
  const header = Buffer.alloc(12);
  header.writeUInt32LE(0x46546c67, 0);
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(12 + 8 + text.length + 8 + body.length, 8);
  const chunk = (type, data) => {
    const head = Buffer.alloc(8);
    head.writeUInt32LE(data.length, 0);
    head.writeUInt32LE(type, 4);
    return Buffer.concat([head, data]);
  };
  fs.writeFileSync(file, Buffer.concat([header, chunk(0x4e4f534a, text), chunk(0x004e4942, body)]));
}

function rename(owner) {
  if (owner && owner.extensions && owner.extensions[EXT]) {
    owner.extensions[KHR] = owner.extensions[EXT];
    delete owner.extensions[EXT];
  }
}

async function khr(input, output) {
  const { json, bin } = readGlb(input);
  const pieces = [bin];
  let length = bin.length;
  for (const view of json.bufferViews || []) {
    const ext = view.extensions && view.extensions[EXT];
    if (!ext) continue;
    if (ext.mode === "ATTRIBUTES") {
      if (ext.buffer !== 0) throw new Error("compressed data outside the GLB chunk");
      const source = bin.subarray(ext.byteOffset || 0, (ext.byteOffset || 0) + ext.byteLength);
      const elements = new Uint8Array(ext.count * ext.byteStride);
      MeshoptDecoder.decodeGltfBuffer(elements, ext.count, ext.byteStride, source, "ATTRIBUTES");
      const stream = Buffer.from(MeshoptEncoder.encodeGltfBuffer(elements, ext.count, ext.byteStride, "ATTRIBUTES", 1));
      const start = length + ((4 - (length % 4)) % 4);
      pieces.push(Buffer.alloc(start - length), stream);
      ext.byteOffset = start;
      ext.byteLength = stream.length;
      length = start + stream.length;
    }
    rename(view);
  }
  for (const buffer of json.buffers || []) rename(buffer);
  json.buffers[0].byteLength = length;
  for (const key of ["extensionsUsed", "extensionsRequired"]) {
    if (json[key]) json[key] = json[key].map((name) => (name === EXT ? KHR : name));
  }
  writeGlb(output, json, Buffer.concat(pieces));
}

// A small deterministic generator (xorshift32), so the streams are the same every run.
function generator(seed) {
  let state = seed >>> 0 || 1;
  return () => {
    state ^= state << 13;
    state >>>= 0;
    state ^= state >>> 17;
    state ^= state << 5;
    state >>>= 0;
    return state / 4294967296;
  };
}

function elementsOf(kind, count, stride, random) {
  const bytes = new Uint8Array(count * stride);
  const view = new DataView(bytes.buffer);
  for (let i = 0; i < count; i++) {
    for (let c = 0; c < stride / 4; c++) {
      const at = i * stride + 4 * c;
      const lane = (kind + c) % 5;
      if (lane === 0) view.setFloat32(at, Math.sin(i * 0.01 + c) * 100 + random() * 1e-3, true);
      else if (lane === 1) {
        view.setUint16(at, (i * 37 + c * 1000) & 0xffff, true);
        view.setUint16(at + 2, (30000 - i * 11) & 0xffff, true);
      } else if (lane === 2) view.setUint32(at, 0x3f800000, true);   // constant
      else if (lane === 3) view.setUint32(at, (random() * 4294967296) >>> 0, true);
      else for (let b = 0; b < 4; b++) bytes[at + b] = (i + b * 3) & 0xff;
    }
  }
  return bytes;
}

async function streams(folder) {
  fs.mkdirSync(folder, { recursive: true });
  const entries = [];
  const save = (name, stream, count, stride, filter) => {
    const decoded = new Uint8Array(count * stride);
    MeshoptDecoder.decodeVertexBuffer(decoded, count, stride, stream, filter);
    fs.writeFileSync(path.join(folder, `${name}.stream`), stream);
    fs.writeFileSync(path.join(folder, `${name}.decoded`), decoded);
    entries.push({ name, count, stride, filter: filter || "NONE" });
  };
  let seed = 1;
  for (const stride of [4, 8, 12, 16, 20, 64]) {
    for (const count of [1, 15, 17, 300, 1000]) {
      for (let level = 0; level <= 3; level++) {
        const random = generator(seed++);
        const elements = elementsOf(seed % 5, count, stride, random);
        const stream = MeshoptEncoder.encodeVertexBufferLevel(elements, count, stride, level, 1);
        save(`v1-s${stride}-n${count}-l${level}`, stream, count, stride);
      }
    }
  }
  for (const stride of [4, 8]) {
    for (const bits of [2, 5, 8, 12, 16]) {
      if (stride === 4 && bits > 8) continue;
      const random = generator(seed++);
      const count = 500;
      const colours = new Float32Array(count * 4);
      for (let i = 0; i < colours.length; i++) colours[i] = i % 4 === 3 ? random() : (Math.sin(i * 0.05) + 1) / 2 * random();
      const filtered = MeshoptEncoder.encodeFilterColor(colours, count, stride, bits);
      const stream = MeshoptEncoder.encodeVertexBufferLevel(filtered, count, stride, 2, 1);
      save(`color-s${stride}-b${bits}`, stream, count, stride, "COLOR");
    }
  }
  fs.writeFileSync(path.join(folder, "streams.json"), JSON.stringify(entries));
}

const [command, ...args] = process.argv.slice(2);
await MeshoptEncoder.ready;
await MeshoptDecoder.ready;
if (command === "khr" && args.length >= 2 && args.length % 2 === 0) {
  for (let i = 0; i < args.length; i += 2) await khr(args[i], args[i + 1]);
}
else if (command === "streams" && args.length === 1) await streams(args[0]);
else {
  process.stderr.write("usage: meshopt-v1.mjs khr IN.glb OUT.glb [...] | streams OUT_DIR\n");
  process.exit(2);
}
