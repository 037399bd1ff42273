// Pose a glTF file with three.js's GLTFLoader and print where three.js puts every vertex,
// as one JSON object on stdout:
//   {"three": revision, "clips": [{"name", "duration"}],
//    "added_roots": [node, ...],                                      // see --add-joint-roots
//    "rotation_error": number,                                        // see --unit-rotations
//    "parts": [{"node", "mesh", "primitive", "skinned", "count"}],   // node, then primitive order
//    "rest": [[x, y, z, x, y, z, ...] per part],                     // as loaded, no clip applied
//    "poses": [{"clip", "time", "parts": [[x, y, z, ...] per part]}]}
// Positions are world space: mesh.getVertexPosition (morph targets, then skinning, in the
// mesh's space), then the mesh's matrixWorld.
//
// Usage: node scripts/threejs-pose.mjs [--add-joint-roots] [--unit-rotations]
//            [--clips-from=OTHER] FILE [CLIP:T1,T2,...]...
//   e.g. node scripts/threejs-pose.mjs Fox.glb 0:0,0.5,1 2:-1,3.2
//
// --clips-from=OTHER: the clips are OTHER's (a glTF file of the same rig, with or without
// a mesh), played on FILE's scene: AnimationMixer binds each track to FILE's node of
// that name and ignores the tracks of nodes FILE lacks. "clips" lists OTHER's clips.
//
// --add-joint-roots: where a drawn skin has joints outside the default scene (invalid
// glTF: "When a skin is referenced by a node within a scene, the common root MUST belong
// to the same scene", section 3.7.3.2; the validator's NODE_SKIN_NO_SCENE), add those
// joints' root nodes to the scene first. three.js neither animates such joints nor
// computes their world matrices (they stay identity); skinrender poses every node.
// Only the original scene's meshes are reported; "added_roots" lists the nodes added.
//
// --unit-rotations: normalize the nodes' rotations and the LINEAR and STEP rotation
// keyframes once loaded. glTF's rotations are unit quaternions (Appendix C: "values of
// the animated property are unit quaternions"; the validator accepts lengths within
// 0.00769 of 1), and skinrender normalizes them as it loads them; three.js uses them as
// they are, and Matrix4.compose of a quaternion of length s is s^2 R + (1 - s^2) I, not
// a rotation. "rotation_error" is the largest |1 - length| that was normalized.
//
// Used by tests/test_threejs_reference.py to check skinrender's posing against an
// independent implementation; install three with `make setup`.
//
// three.js in node has no DOM (no fetch of external files, no image decoding), and only
// geometry and animation are compared, so the file is rewritten in memory first: its
// images, textures, samplers and materials are dropped, and all of its buffers (the GLB's
// BIN chunk, data: URIs, files beside it; never a file outside its folder) are joined into
// the one BIN chunk of a GLB that three.js parses from memory. A buffer without data (a
// meshopt fallback) becomes zeros of its byteLength; EXT_ and KHR_meshopt_compression's own
// buffer references move with the buffers.
//
// Compressed files are decoded by three.js's own decoders: EXT_ and KHR_meshopt_compression by
// examples/jsm/libs/meshopt_decoder.module.js, KHR_draco_mesh_compression by DRACOLoader
// with examples/jsm/libs/draco/draco_decoder.wasm (Google's decoder, WebAssembly).
// DRACOLoader runs the decoder in a Web Worker made from a Blob URL; node has neither
// Worker nor file fetches, so its library files are read from node_modules and its worker
// runs in this process, in a vm context of its own (InProcessWorker below): the same
// worker code, the same decoder, on this thread.
import { resolveObjectURL } from "node:buffer";
import fs from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";
import vm from "node:vm";
import * as THREE from "three";
import { DRACOLoader } from "three/addons/loaders/DRACOLoader.js";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";
import { MeshoptDecoder } from "three/addons/libs/meshopt_decoder.module.js";

const DRACO_FOLDER = path.join(path.dirname(fileURLToPath(import.meta.resolve("three"))),
                               "..", "examples", "jsm", "libs", "draco");

// A Web Worker's interface over a vm context in this process: the worker's script is the
// Blob behind its URL; messages go through queued microtasks, as a worker's are queued.
class InProcessWorker {
  constructor(url) {
    const context = { console, WebAssembly, setTimeout, clearTimeout, TextDecoder };
    context.self = context;
    context.postMessage = (data) => queueMicrotask(() => this.onmessage?.({ data: mainRealm(data) }));
    vm.createContext(context);
    this.context = context;
    this.ready = resolveObjectURL(url).text().then((source) => vm.runInContext(source, context));
  }
  postMessage(data) {
    this.ready.then(() => this.context.onmessage({ data }));
  }
  terminate() {}
}

// The worker's typed arrays belong to its context's realm; three.js tests some with
// instanceof, so they come back as this realm's arrays (a worker's would be cloned too).
function mainRealm(message) {
  const copy = (array) => new globalThis[array.constructor.name](array);
  const geometry = message.geometry;
  if (geometry) {
    if (geometry.index) geometry.index.array = copy(geometry.index.array);
    for (const attribute of geometry.attributes) attribute.array = copy(attribute.array);
  }
  return message;
}

class NodeDRACOLoader extends DRACOLoader {
  _loadLibrary(url, responseType) {
    const bytes = fs.readFileSync(path.join(DRACO_FOLDER, path.basename(url)));
    return Promise.resolve(responseType === "text" ? bytes.toString("utf8")
      : bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength));
  }
}

globalThis.Worker = InProcessWorker;
const dracoLoader = new NodeDRACOLoader();
dracoLoader.setWorkerLimit(1);

const GLB_MAGIC = 0x46546c67, JSON_CHUNK = 0x4e4f534a, BIN_CHUNK = 0x004e4942;

function fail(message) {
  process.stderr.write(`threejs-pose: ${message}\n`);
  process.exit(1);
}

// The file's JSON and its GLB BIN chunk (null for a .gltf).
function readContainer(file) {
  const bytes = fs.readFileSync(file);
  if (bytes.length >= 12 && bytes.readUInt32LE(0) === GLB_MAGIC) {
    let json = null, bin = null;
    for (let offset = 12; offset + 8 <= bytes.length;) {
      const length = bytes.readUInt32LE(offset), type = bytes.readUInt32LE(offset + 4);
      const chunk = bytes.subarray(offset + 8, offset + 8 + length);
      if (type === JSON_CHUNK && json === null) json = JSON.parse(new TextDecoder().decode(chunk));
      else if (type === BIN_CHUNK && bin === null) bin = chunk;
      offset += 8 + length;
    }
    if (json === null) fail(`${file}: no JSON chunk`);
    return { json, bin };
  }
  return { json: JSON.parse(bytes.toString("utf8")), bin: null };
}

function bufferBytes(file, json, bin, index) {
  const buffer = json.buffers[index];
  if (buffer.uri === undefined) {
    if (index === 0 && bin !== null) return bin;
    return Buffer.alloc(buffer.byteLength);     // a placeholder (a meshopt fallback)
  }
  const match = /^data:[^,]*?(;base64)?,(.*)$/s.exec(buffer.uri);
  if (match) {
    return match[1] ? Buffer.from(match[2], "base64") : Buffer.from(decodeURIComponent(match[2]));
  }
  const folder = path.resolve(path.dirname(file));
  const target = path.resolve(folder, decodeURIComponent(buffer.uri));
  if (!target.startsWith(folder + path.sep)) fail(`${file}: buffer ${index} leaves the folder`);
  return fs.readFileSync(target);
}

// The default scene and the set of nodes it holds (a file without scenes gets one that
// holds every root node, as skinrender shows it).
function defaultScene(json) {
  const nodes = json.nodes || [];
  if (!(json.scenes || []).length) {
    const children = new Set(nodes.flatMap((node) => node.children || []));
    json.scenes = [{ nodes: nodes.map((_, i) => i).filter((i) => !children.has(i)) }];
    json.scene = 0;
  }
  const scene = json.scenes[json.scene ?? 0];
  const held = new Set(), stack = [...(scene.nodes || [])];
  while (stack.length) {
    const i = stack.pop();
    if (!held.has(i)) { held.add(i); stack.push(...(nodes[i].children || [])); }
  }
  return { scene, held };
}

// Adds to the scene the root of every joint of a drawn skin that the scene lacks.
function addJointRoots(json, scene, held) {
  const parent = new Map();
  (json.nodes || []).forEach((node, i) => (node.children || []).forEach((c) => parent.set(c, i)));
  const added = [];
  for (const i of held) {
    const skin = json.nodes[i].skin;
    if (skin === undefined || json.nodes[i].mesh === undefined) continue;
    for (let joint of json.skins[skin].joints) {
      if (held.has(joint)) continue;
      while (parent.has(joint)) joint = parent.get(joint);
      if (!added.includes(joint) && !(scene.nodes || []).includes(joint)) added.push(joint);
    }
  }
  scene.nodes = [...(scene.nodes || []), ...added];
  return added.sort((a, b) => a - b);
}

// A GLB (ArrayBuffer) of the file's geometry and animation: one buffer, no images,
// textures, samplers or materials; the default scene's nodes (before any joint roots
// were added) and the roots added.
function geometryGlb(file, jointRoots) {
  const { json, bin } = readContainer(file);
  const { scene, held } = defaultScene(json);
  const added = jointRoots ? addJointRoots(json, scene, held) : [];
  const parts = [], starts = [];
  let length = 0;
  for (let i = 0; i < (json.buffers || []).length; i++) {
    length = Math.ceil(length / 16) * 16;      // keeps every accessor's alignment
    starts.push(length);
    const bytes = bufferBytes(file, json, bin, i);
    parts.push([length, bytes]);
    length += bytes.length;
  }
  const data = Buffer.alloc(Math.ceil(length / 4) * 4);
  for (const [start, bytes] of parts) bytes.copy(data, start);
  for (const view of json.bufferViews || []) {
    view.byteOffset = (view.byteOffset || 0) + starts[view.buffer];
    view.buffer = 0;
    const meshopt = view.extensions?.EXT_meshopt_compression ?? view.extensions?.KHR_meshopt_compression;
    if (meshopt) {
      meshopt.byteOffset = (meshopt.byteOffset || 0) + starts[meshopt.buffer];
      meshopt.buffer = 0;
    }
  }
  json.buffers = length ? [{ byteLength: data.length }] : [];
  for (const key of ["images", "textures", "samplers", "materials"]) delete json[key];
  for (const mesh of json.meshes || []) {
    for (const primitive of mesh.primitives) {
      delete primitive.material;
      if (primitive.extensions) delete primitive.extensions.KHR_materials_variants;
    }
  }
  let text = Buffer.from(JSON.stringify(json), "utf8");
  text = Buffer.concat([text, Buffer.alloc((4 - (text.length % 4)) % 4, 0x20)]);
  const total = 12 + 8 + text.length + (data.length ? 8 + data.length : 0);
  const glb = Buffer.alloc(total);
  glb.writeUInt32LE(GLB_MAGIC, 0);
  glb.writeUInt32LE(2, 4);
  glb.writeUInt32LE(total, 8);
  glb.writeUInt32LE(text.length, 12);
  glb.writeUInt32LE(JSON_CHUNK, 16);
  text.copy(glb, 20);
  if (data.length) {
    glb.writeUInt32LE(data.length, 20 + text.length);
    glb.writeUInt32LE(BIN_CHUNK, 24 + text.length);
    data.copy(glb, 28 + text.length);
  }
  return { glb: glb.buffer.slice(glb.byteOffset, glb.byteOffset + glb.byteLength), held, added };
}

// The meshes three.js draws, each with its glTF node and primitive, in node order, then
// primitive order (as skinrender orders its parts); only those of the nodes in ``held``.
function drawnMeshes(gltf, held) {
  const associations = gltf.parser.associations;
  const meshes = [];
  gltf.scene.traverse((object) => {
    if (!object.isMesh) return;           // points and lines are not drawn by skinrender
    const own = associations.get(object) || {};
    let holder = object;
    while (holder && (associations.get(holder) || {}).nodes === undefined) holder = holder.parent;
    if (!holder) fail(`a mesh with no glTF node: ${object.name}`);
    const node = associations.get(holder).nodes;
    const primitive = own.primitives ?? 0;
    if (held.has(node)) meshes.push({ object, node, mesh: own.meshes, primitive });
  });
  return meshes.sort((a, b) => a.node - b.node || a.primitive - b.primitive);
}

// Normalizes what three.js keeps of the file's rotations (see --unit-rotations); returns
// the largest |1 - length| it met.
function unitRotations(gltf) {
  let error = 0;
  const unit = (values, offset) => {
    const length = Math.hypot(...values.slice(offset, offset + 4));
    error = Math.max(error, Math.abs(1 - length));
    for (let k = 0; k < 4; k++) values[offset + k] /= length;
  };
  const objects = new Set();
  gltf.scene.traverse((object) => objects.add(object));
  gltf.scene.traverse((object) => {
    for (const bone of object.skeleton?.bones || []) objects.add(bone);
  });
  for (const object of objects) {
    const q = object.quaternion;
    const values = [q.x, q.y, q.z, q.w];
    unit(values, 0);
    q.set(...values);
  }
  for (const clip of gltf.animations) {
    for (const track of clip.tracks) {
      // CUBICSPLINE keeps its tangents and values as they are: the spline's result is
      // normalized (by three.js and skinrender alike).
      if (!(track instanceof THREE.QuaternionKeyframeTrack) ||
          track.createInterpolant.isInterpolantFactoryMethodGLTFCubicSpline) continue;
      for (let offset = 0; offset < track.values.length; offset += 4) unit(track.values, offset);
    }
  }
  return error;
}

const vertex = new THREE.Vector3();

// Every drawn mesh's world-space vertices, flat [x, y, z, ...].
function worldVertices(gltf, meshes) {
  gltf.scene.updateMatrixWorld(true);
  for (const { object } of meshes) if (object.isSkinnedMesh) object.skeleton.update();
  return meshes.map(({ object }) => {
    const count = object.geometry.getAttribute("position").count;
    const out = new Array(3 * count);
    for (let i = 0; i < count; i++) {
      object.getVertexPosition(i, vertex).applyMatrix4(object.matrixWorld);
      out[3 * i] = vertex.x;
      out[3 * i + 1] = vertex.y;
      out[3 * i + 2] = vertex.z;
    }
    return out;
  });
}

// The clip played once from 0 and held at its ends: times before 0 show time 0, times
// past the duration show the last frame, as skinrender clamps.
function posesOf(gltf, meshes, clip, clipIndex, times) {
  const mixer = new THREE.AnimationMixer(gltf.scene);
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  return times.map((time) => {
    action.reset().play();                // a finished (paused) action starts over
    mixer.setTime(time);
    return { clip: clipIndex, time, parts: worldVertices(gltf, meshes) };
  });
}

const OPTIONS = ["--add-joint-roots", "--unit-rotations"];
const CLIPS_FROM = "--clips-from=";

async function main() {
  const options = new Set(), args = process.argv.slice(2);
  let clipsFrom = null;
  while (args.length && args[0].startsWith("--")) {
    const option = args.shift();
    if (option.startsWith(CLIPS_FROM)) clipsFrom = option.slice(CLIPS_FROM.length);
    else options.add(option);
  }
  for (const option of options) if (!OPTIONS.includes(option)) fail(`unknown option ${option}`);
  const [file, ...requests] = args;
  if (!file) fail(`usage: threejs-pose.mjs [${OPTIONS.join("] [")}] [${CLIPS_FROM}OTHER] FILE [CLIP:T1,T2,...]...`);
  const { glb, held, added } = geometryGlb(file, options.has("--add-joint-roots"));
  // A fresh load per clip: no clip sees another's leftovers.
  let rotationError = 0;
  const load = async () => {
    const loader = new GLTFLoader().setDRACOLoader(dracoLoader).setMeshoptDecoder(MeshoptDecoder);
    const loaded = await loader.parseAsync(glb.slice(0), "");
    if (options.has("--unit-rotations")) {
      rotationError = Math.max(rotationError, unitRotations(loaded));
    }
    return loaded;
  };
  const gltf = await load();
  const meshes = drawnMeshes(gltf, held);
  let animations = gltf.animations;
  if (clipsFrom !== null) {
    const other = await new GLTFLoader().parseAsync(geometryGlb(clipsFrom, false).glb, "");
    if (options.has("--unit-rotations")) rotationError = Math.max(rotationError, unitRotations(other));
    animations = other.animations;
  }
  const result = {
    three: THREE.REVISION,
    added_roots: added,
    rotation_error: 0,
    clips: animations.map((clip) => ({ name: clip.name, duration: clip.duration })),
    parts: meshes.map(({ object, node, mesh, primitive }) => ({
      node, mesh, primitive, skinned: object.isSkinnedMesh === true,
      count: object.geometry.getAttribute("position").count })),
    rest: worldVertices(gltf, meshes),
    poses: [],
  };
  for (const request of requests) {
    const match = /^(\d+):(.+)$/.exec(request);
    if (!match) fail(`not CLIP:T1,T2,...: ${request}`);
    const clip = Number(match[1]);
    const times = match[2].split(",").map(Number);
    if (clip >= animations.length) fail(`${clipsFrom ?? file} has no clip ${clip}`);
    if (times.some(Number.isNaN)) fail(`not a list of times: ${match[2]}`);
    const fresh = await load();
    const played = clipsFrom === null ? fresh.animations[clip] : animations[clip];
    result.poses.push(...posesOf(fresh, drawnMeshes(fresh, held), played, clip, times));
  }
  result.rotation_error = rotationError;
  process.stdout.write(JSON.stringify(result) + "\n");
}

await main();
